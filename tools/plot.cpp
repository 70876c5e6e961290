/// PLplot charts of the CLI (see plot.hpp): the `mem` driver draws into an RGB buffer of the
/// picture's size, so nothing touches a file or a display here.
#include "plot.hpp"

#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <opencv2/imgproc.hpp>

namespace onlinesurg::cli::plot {
namespace {

/// PLplot's `mem` driver counts 4 device pixels per millimetre of the page.
constexpr double kPixelsPerMm = 4.0;
/// Character height in mm at text scale 1 (PLplot's Hershey fonts), ≈ 12 px.
constexpr double kCharMm = 3.0;
constexpr double kLegendScale = 0.85;

std::mutex& plplot_mutex() {
  static std::mutex m;
  return m;
}

/// One PLplot session drawing into a white W × H picture; `picture()` ends it.
class Canvas {
 public:
  Canvas(int width, int height)
      : lock_(plplot_mutex()),
        width_(width),
        height_(height),
        rgb_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 255) {
    plsdev("mem");
    plsmem(width, height, rgb_.data());
    plinit();
    pladv(0);
    plschr(kCharMm, 1.0);
    plwidth(1);
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  ~Canvas() {
    if (!ended_) plend();
  }

  /// World coordinates = pixels of the picture, y downwards (layout of labels and cells).
  void pixel_frame() const {
    plvpor(0, 1, 0, 1);
    plwind(0, width_, height_, 0);
  }

  /// Ends the session; the picture as CV_8UC3 BGR.
  cv::Mat picture() {
    plend();
    ended_ = true;
    cv::Mat rgb(height_, width_, CV_8UC3, rgb_.data());
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    return bgr;
  }

 private:
  std::lock_guard<std::mutex> lock_;
  int width_, height_;
  std::vector<unsigned char> rgb_;
  bool ended_ = false;
};

void use_colour(Colour c) {
  plscol0(15, c.r, c.g, c.b);
  plcol0(15);
}

/// PLplot reads '#' as an escape; a literal one is doubled.
std::string escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

/// Text with its baseline at (x, y) of the pixel frame; `just` 0 left, 0.5 centred, 1 right
/// aligned (PLplot's reference point is half a character above the baseline).
void text(double x, double y, const std::string& s, double scale = 1.0, double just = 0.0,
          Colour colour = kBlack) {
  use_colour(colour);
  plschr(0, scale);
  plptex(x, y - 0.5 * kCharMm * kPixelsPerMm * scale, 1, 0, just, escaped(s).c_str());
  plschr(0, 1.0);
}

/// Width in px of `s` at text scale `scale`, an upper estimate for the Hershey fonts.
int text_width_px(const std::string& s, double scale) {
  return static_cast<int>(
      std::ceil(static_cast<double>(s.size()) * kCharMm * kPixelsPerMm * scale));
}

/// A solid rectangle in the pixel frame (horizontal strokes half a pixel apart, so the `mem`
/// driver, which has no solid fills of its own, leaves no gaps).
void fill_rect(double x0, double y0, double x1, double y1, Colour colour) {
  use_colour(colour);
  for (double y = y0 + 0.25; y < y1; y += 0.5) pljoin(x0, y, x1, y);
}

void stroke_rect(double x0, double y0, double x1, double y1, Colour colour) {
  use_colour(colour);
  const PLFLT xs[5] = {x0, x1, x1, x0, x0}, ys[5] = {y0, y0, y1, y1, y0};
  plline(5, xs, ys);
}

/// The finite ranges of all series (an empty or flat range is widened by 1).
struct Ranges {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
};

Ranges data_ranges(const LineChart& chart, double plot_w, double plot_h) {
  Ranges r;
  for (const Series& s : chart.series) {
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      r.x0 = std::min(r.x0, s.x[i]), r.x1 = std::max(r.x1, s.x[i]);
      r.y0 = std::min(r.y0, s.y[i]), r.y1 = std::max(r.y1, s.y[i]);
    }
  }
  if (!(r.x1 > r.x0)) r.x0 = std::isfinite(r.x0) ? r.x0 - 1 : 0, r.x1 = r.x0 + 2;
  if (!(r.y1 > r.y0)) r.y0 = std::isfinite(r.y0) ? r.y0 - 1 : 0, r.y1 = r.y0 + 2;
  const double pad = 0.05 * (r.y1 - r.y0);
  r.y0 -= pad, r.y1 += pad;
  if (chart.equal_aspect) {
    const double s = std::max((r.x1 - r.x0) / plot_w, (r.y1 - r.y0) / plot_h);
    const double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
    r.x0 = cx - 0.5 * s * plot_w, r.x1 = cx + 0.5 * s * plot_w;
    r.y0 = cy - 0.5 * s * plot_h, r.y1 = cy + 0.5 * s * plot_h;
  }
  return r;
}

/// Draws a series as lines between finite neighbours (a lone finite point as a dot).
void draw_series(const Series& s) {
  use_colour(s.colour);
  plwidth(2);
  std::vector<PLFLT> xs, ys;
  const auto flush = [&] {
    if (xs.size() > 1) plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
    if (xs.size() == 1) plpoin(1, xs.data(), ys.data(), 17);
    xs.clear(), ys.clear();
  };
  for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
      xs.push_back(s.x[i]), ys.push_back(s.y[i]);
    } else {
      flush();
    }
  }
  flush();
  plwidth(1);
}

/// The legend in the top right corner of the plot area, on white, right edge at `x_right`.
void draw_legend(const std::vector<Series>& series, double x_right, double y_top) {
  if (series.empty()) return;
  int text_w = 0;
  for (const Series& s : series) text_w = std::max(text_w, text_width_px(s.name, kLegendScale));
  const double x_text = x_right - text_w, x_line = x_text - 30;
  fill_rect(x_line - 6, y_top, x_right + 4, y_top + 18.0 * static_cast<double>(series.size()) + 6,
            {255, 255, 255});
  double y = y_top + 16;
  for (const Series& s : series) {
    use_colour(s.colour);
    plwidth(2);
    pljoin(x_line, y - 4, x_text - 6, y - 4);
    plwidth(1);
    text(x_text, y, s.name, kLegendScale);
    y += 18;
  }
}

/// The colour scale of Scatter3d at t ∈ [0, 1]: dark blue, teal, green, yellow (viridis-like,
/// ordered in lightness, so it reads in grey too).
Colour scale_colour(double t) {
  static constexpr Colour kStops[] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  const double s = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(s));
  const double f = s - i;
  const auto mix = [f](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + (b - a) * f));
  };
  return {mix(kStops[i].r, kStops[i + 1].r), mix(kStops[i].g, kStops[i + 1].g),
          mix(kStops[i].b, kStops[i + 1].b)};
}

/// Tick labels of a camera-frame box: y and z are drawn negated, their labels are not.
void camera_frame_label(PLINT axis, PLFLT value, char* label, PLINT length, PLPointer) {
  const double v = axis == PL_X_AXIS ? value : -value;
  std::snprintf(label, static_cast<std::size_t>(length), "%.3g", std::abs(v) < 1e-9 ? 0.0 : v);
}

/// The finite bounding box of the points and curves (an empty or flat side widened).
std::pair<Eigen::Vector3d, Eigen::Vector3d> box_of(const Scatter3d& chart) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  const auto add = [&](const Eigen::Vector3d& p) {
    if (p.allFinite()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  };
  for (const Eigen::Vector3d& p : chart.points) add(p);
  for (const Series3d& s : chart.lines)
    for (const Eigen::Vector3d& p : s.points) add(p);
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(lo(k))) lo(k) = 0, hi(k) = 1;
    if (!(hi(k) > lo(k))) lo(k) -= 0.5, hi(k) += 0.5;
  }
  return {lo, hi};
}

/// A vertical colour bar from `lo` (bottom) to `hi` (top) in the pixel frame.
void colour_bar(double x, double y0, double y1, double lo, double hi, const std::string& label) {
  for (double y = y0; y < y1; y += 1.0)
    fill_rect(x, y, x + 16, y + 1.0, scale_colour((y1 - y) / (y1 - y0)));
  stroke_rect(x, y0, x + 16, y1, kBlack);
  char value[32];
  for (int k = 0; k <= 4; ++k) {
    std::snprintf(value, sizeof value, "%.3g", lo + (hi - lo) * k / 4.0);
    text(x + 22, y1 - (y1 - y0) * k / 4.0 + 5, value, 0.75);
  }
  text(x - 10, y0 - 10, label, 0.8);
}

}  // namespace

Series indexed_series(std::string name, Colour colour, std::vector<double> y) {
  std::vector<double> x(y.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i);
  return {std::move(name), colour, std::move(x), std::move(y)};
}

cv::Mat line_chart(const LineChart& chart) {
  const int W = chart.width, H = chart.height, left = 70, right = 20, top = 40, bottom = 50;
  const Ranges r = data_ranges(chart, W - left - right, H - top - bottom);
  Canvas canvas(W, H);
  plvpor(static_cast<double>(left) / W, 1.0 - static_cast<double>(right) / W,
         static_cast<double>(bottom) / H, 1.0 - static_cast<double>(top) / H);
  plwind(r.x0, r.x1, chart.flip_y ? r.y1 : r.y0, chart.flip_y ? r.y0 : r.y1);
  use_colour({225, 225, 225});
  plbox("g", 0, 0, "g", 0, 0);
  use_colour(kBlack);
  plschr(0, 0.8);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  plschr(0, 1.0);
  pllab(escaped(chart.x_label).c_str(), escaped(chart.y_label).c_str(),
        escaped(chart.title).c_str());
  for (const Series& s : chart.series) draw_series(s);
  canvas.pixel_frame();
  draw_legend(chart.series, W - right - 6, top + 6);
  return canvas.picture();
}

cv::Mat scatter_3d(const Scatter3d& chart) {
  const int W = chart.width, H = chart.height, bar = 150;
  const auto [lo, hi] = box_of(chart);
  const Eigen::Vector3d sign(1.0, chart.camera_frame ? -1.0 : 1.0, chart.camera_frame ? -1.0 : 1.0);
  const Eigen::Vector3d a = lo.cwiseProduct(sign), b = hi.cwiseProduct(sign);
  const Eigen::Vector3d p0 = a.cwiseMin(b), p1 = a.cwiseMax(b);  // the drawn box
  Canvas canvas(W, H);
  // The box spans about 1.7 of the window's 2 horizontally: room for the labels (PLplot clips
  // text to the viewport).
  plvpor(0.02, 1.0 - static_cast<double>(bar) / W, 0.02, 0.9);
  plwind(-1.0, 1.0, -0.9, 1.3);
  plw3d(1.2, 1.2, 1.0, p0.x(), p1.x(), p0.y(), p1.y(), p0.z(), p1.z(), chart.altitude_deg,
        chart.azimuth_deg);
  if (chart.camera_frame) plslabelfunc(camera_frame_label, nullptr);
  use_colour(kBlack);
  plschr(0, 0.8);
  const char* xy = chart.camera_frame ? "bnostu" : "bnstu";
  plbox3(xy, escaped(chart.x_label).c_str(), 0, 0, xy, escaped(chart.y_label).c_str(), 0, 0,
         chart.camera_frame ? "bcdmnostuv" : "bcdmnstuv", escaped(chart.z_label).c_str(), 0, 0);
  plslabelfunc(nullptr, nullptr);
  plschr(0, 1.0);
  constexpr int kBins = 32;  // one colour per bin of z: plpoin3 draws one colour per call
  std::vector<std::vector<PLFLT>> bx(kBins), by(kBins), bz(kBins);
  for (const Eigen::Vector3d& p : chart.points) {
    if (!p.allFinite()) continue;
    const int k =
        std::clamp(static_cast<int>((p.z() - lo.z()) / (hi.z() - lo.z()) * kBins), 0, kBins - 1);
    bx[k].push_back(p.x() * sign.x()), by[k].push_back(p.y() * sign.y());
    bz[k].push_back(p.z() * sign.z());
  }
  for (int k = 0; k < kBins; ++k) {
    if (bx[k].empty()) continue;
    use_colour(scale_colour((k + 0.5) / kBins));
    plpoin3(static_cast<PLINT>(bx[k].size()), bx[k].data(), by[k].data(), bz[k].data(), 1);
  }
  std::vector<Series> legend;
  for (const Series3d& s : chart.lines) {
    std::vector<PLFLT> xs, ys, zs;
    for (const Eigen::Vector3d& p : s.points)
      if (p.allFinite())
        xs.push_back(p.x() * sign.x()), ys.push_back(p.y() * sign.y()),
            zs.push_back(p.z() * sign.z());
    use_colour(s.colour);
    if (xs.size() > 1) plline3(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), zs.data());
    plssym(0, 0.6);  // the `mem` driver draws 1 px lines: small circles make the curve stand out
    plpoin3(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), zs.data(), 4);
    plssym(0, 1.0);
    legend.push_back({s.name, s.colour, {}, {}});
  }
  use_colour(kBlack);
  plmtex("t", 1.5, 0.5, 0.5, escaped(chart.title).c_str());
  canvas.pixel_frame();
  colour_bar(W - bar + 40, 70, H - 90, lo.z(), hi.z(), chart.colour_label);
  draw_legend(legend, W - bar - 10, 44);
  return canvas.picture();
}

cv::Mat bar_chart(const BarChart& chart) {
  const int rows = static_cast<int>(chart.row_labels.size());
  const int top = 44, left = chart.label_width, W = chart.width, row_h = chart.row_height;
  const int H = top + row_h * rows + 30;
  const std::size_t n = chart.series_names.size();
  double max_value = 1.0;
  for (const auto& row : chart.values)
    for (const double v : row)
      if (std::isfinite(v)) max_value = std::max(max_value, v);
  max_value = std::ceil(max_value / 10.0) * 10.0;
  const double px_per_unit = (W - left - 60) / max_value;
  Canvas canvas(W, H);
  canvas.pixel_frame();
  text(10, 17, chart.title, 1.0);
  for (std::size_t s = 0; s < n; ++s) {
    const double x = left + 140.0 * static_cast<double>(s);
    fill_rect(x, 26, x + 14, 36, chart.series_colours[s]);
    text(x + 20, 36, chart.series_names[s], 0.9);
  }
  const double bar_h = (row_h - 4.0) / static_cast<double>(std::max<std::size_t>(n, 1));
  for (int i = 0; i < rows; ++i) {
    const double y = top + i * row_h;
    text(10, y + 17, chart.row_labels[static_cast<std::size_t>(i)], 0.85);
    for (std::size_t s = 0; s < n && s < chart.values[static_cast<std::size_t>(i)].size(); ++s) {
      const double v = chart.values[static_cast<std::size_t>(i)][s];
      if (!std::isfinite(v)) continue;
      const double w = std::max(1.0, std::round(v * px_per_unit));
      const double y0 = y + 2 + bar_h * static_cast<double>(s);
      fill_rect(left, y0, left + w, y0 + bar_h - 1, chart.series_colours[s]);
      if (chart.print_last_value && s + 1 == n) {
        char value[32];
        std::snprintf(value, sizeof(value), "%.1f", v);
        text(left + w + 4, y0 + bar_h - 1, value, 0.75);
      }
    }
  }
  const double axis_y = top + row_h * rows + 4;
  use_colour(kBlack);
  pljoin(left, axis_y, W - 60, axis_y);
  for (double p = 0; p <= max_value + 1e-9; p += 10.0) {
    const double x = left + std::round(p * px_per_unit);
    use_colour(kBlack);
    pljoin(x, axis_y, x, axis_y + 4);
    text(x, axis_y + 18, std::to_string(static_cast<int>(p)) + chart.unit, 0.75, 0.5);
  }
  return canvas.picture();
}

cv::Mat heat_map(const HeatMap& map) {
  const int rows = static_cast<int>(map.shade.rows()), cols = static_cast<int>(map.shade.cols());
  const int cell = map.cell, left = map.label_width, top = 70, bottom = 150;
  const int W = std::max({left + cols * cell + 20, text_width_px(map.title, 1.3) + 20,
                          text_width_px(map.caption, 1.0) + 20});
  const int H = top + rows * cell + bottom;
  Canvas canvas(W, H);
  canvas.pixel_frame();
  text(10, 28, map.title, 1.3);
  text(10, 54, map.subtitle, 0.9, 0, {80, 80, 80});
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const auto ru = static_cast<std::size_t>(r), cu = static_cast<std::size_t>(c);
      const double share = std::clamp(map.shade(r, c), 0.0, 1.0);
      const Colour full = map.colour[ru][cu];
      const auto mix = [share](std::uint8_t v) {
        return static_cast<std::uint8_t>(std::lround(255 - (255 - v) * share));
      };
      const double x0 = left + c * cell, y0 = top + r * cell;
      fill_rect(x0, y0, x0 + cell, y0 + cell, {mix(full.r), mix(full.g), mix(full.b)});
      stroke_rect(x0, y0, x0 + cell, y0 + cell, {160, 160, 160});
      plwidth(2);
      text(x0 + cell / 2.0, y0 + cell / 2.0 + 7, map.text[ru][cu], 1.4, 0.5);
      plwidth(1);
    }
    text(8, top + r * cell + cell / 2.0 + 6, map.row_labels[static_cast<std::size_t>(r)]);
  }
  for (int c = 0; c < cols; ++c) {
    // Staggered column labels: long names do not run into each other.
    const double y = top + rows * cell + 22 + (c % 2) * 22;
    text(left + c * cell + 2, y, map.column_labels[static_cast<std::size_t>(c)], 0.85);
  }
  text(10, top + rows * cell + 100, map.caption);
  return canvas.picture();
}

}  // namespace onlinesurg::cli::plot

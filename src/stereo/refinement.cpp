#include "onlinesurg/stereo/refinement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::stereo {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void check_map(const cv::Mat& m, const char* name) {
  check_argument(!m.empty() && m.type() == CV_32FC1, name,
                 " disparity must be non-empty CV_32FC1, got type ", m.type());
}
}  // namespace

SubpixelFit parse_subpixel_fit(const std::string& name) {
  if (name == "none") return SubpixelFit::kNone;
  if (name == "parabola") return SubpixelFit::kParabola;
  if (name == "equiangular") return SubpixelFit::kEquiangular;
  throw InvalidArgument("sub-pixel fit must be none, parabola or equiangular, got '" + name + "'");
}

std::string to_string(SubpixelFit fit) {
  return enum_name(fit, {"none", "parabola", "equiangular"});
}

bool SubpixelOptions::is_valid(std::string* why) const {
  if (fit != SubpixelFit::kNone && fit != SubpixelFit::kParabola &&
      fit != SubpixelFit::kEquiangular) {
    if (why) *why = "fit must be none, parabola or equiangular";
    return false;
  }
  if (window_radius < 0 || window_radius > 5) {
    if (why)
      *why = onlinesurg::detail::concat("window_radius must be in [0, 5], got ", window_radius);
    return false;
  }
  return true;
}

double subpixel_offset(SubpixelFit fit, double cm, double c0, double cp) {
  double den = 0;
  if (fit == SubpixelFit::kParabola) den = 2 * (cm - 2 * c0 + cp);
  if (fit == SubpixelFit::kEquiangular) den = 2 * std::max(cm - c0, cp - c0);
  if (!(den > 0)) return 0.0;
  return std::clamp((cm - cp) / den, -0.5, 0.5);
}

cv::Mat subpixel_disparity(const CostVolume& unary, const std::vector<int>& labels,
                           const SubpixelOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("SubpixelOptions: " + why);
  const int w = unary.width, h = unary.height, L = unary.labels;
  check_argument(labels.size() == static_cast<size_t>(w) * static_cast<size_t>(h),
                 "sub-pixel: ", labels.size(), " labels for a ", w, "x", h, " volume");
  cv::Mat out(h, w, CV_32FC1);
  const int r = options.window_radius;
  for (int y = 0; y < h; ++y) {
    float* o = out.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const int d = labels[static_cast<size_t>(y) * w + x];
      check_argument(d >= 0 && d < L, "sub-pixel: label ", d, " at (", x, ", ", y, ") outside [0, ",
                     L, ")");
      o[x] = static_cast<float>(d);
      if (options.fit == SubpixelFit::kNone || d == 0 || d == L - 1) continue;
      std::int64_t cm = 0, c0 = 0, cp = 0;
      for (int qy = std::max(0, y - r); qy <= std::min(h - 1, y + r); ++qy) {
        for (int qx = std::max(0, x - r); qx <= std::min(w - 1, x + r); ++qx) {
          // Only pixels of the same surface (labels within 1): across a depth edge the other
          // surface's costs at d ± 1 are unrelated to this pixel's minimum.
          const int dq = labels[static_cast<size_t>(qy) * w + qx];
          if (dq < d - 1 || dq > d + 1) continue;
          const int16_t* c = unary.pixel(qx, qy) + d;
          cm += c[-1];
          c0 += c[0];
          cp += c[1];
        }
      }
      o[x] += static_cast<float>(subpixel_offset(options.fit, static_cast<double>(cm),
                                                 static_cast<double>(c0), static_cast<double>(cp)));
    }
  }
  return out;
}

bool RefinementOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  std::string sub;
  if (!subpixel.is_valid(&sub)) return fail("subpixel: " + sub);
  if (!(lr_tolerance >= 0 && std::isfinite(lr_tolerance)))
    return fail(onlinesurg::detail::concat("lr_tolerance must be >= 0, got ", lr_tolerance));
  if (speckle_max_size < 0)
    return fail(
        onlinesurg::detail::concat("speckle_max_size must be >= 0, got ", speckle_max_size));
  if (!(speckle_max_diff > 0))
    return fail(onlinesurg::detail::concat("speckle_max_diff must be > 0, got ", speckle_max_diff));
  if (bilateral_radius < 0 || bilateral_radius > 20)
    return fail(
        onlinesurg::detail::concat("bilateral_radius must be in [0, 20], got ", bilateral_radius));
  if (!(bilateral_sigma_space > 0) || !(bilateral_sigma_disparity > 0))
    return fail("bilateral sigmas must be > 0");
  return true;
}

cv::Mat left_right_check(const cv::Mat& left, const cv::Mat& right, double tolerance) {
  check_map(left, "left");
  check_map(right, "right");
  check_argument(left.size() == right.size(), "left and right disparity maps differ in size");
  check_argument(std::isfinite(tolerance) && tolerance >= 0, "LR tolerance must be >= 0, got ",
                 tolerance);
  cv::Mat out(left.size(), CV_32FC1, cv::Scalar(kNaN));
  for (int y = 0; y < left.rows; ++y) {
    const float* l = left.ptr<float>(y);
    const float* r = right.ptr<float>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < left.cols; ++x) {
      if (!std::isfinite(l[x])) continue;
      const int xr = static_cast<int>(std::lround(x - l[x]));
      if (xr < 0 || xr >= left.cols || !std::isfinite(r[xr])) continue;
      if (std::abs(l[x] - r[xr]) <= tolerance)
        o[x] = 0.5f * (l[x] + r[xr]);  // ERRATA (3.63): the mean
    }
  }
  return out;
}

int remove_speckles(cv::Mat& disparity, int max_size, double max_diff) {
  check_map(disparity, "speckle");
  check_argument(max_size >= 0 && max_diff > 0,
                 "speckle parameters must be max_size >= 0, max_diff > 0");
  if (max_size == 0) return 0;
  const int w = disparity.cols, h = disparity.rows;
  std::vector<int> segment(static_cast<size_t>(w) * h, -1);
  std::vector<int> stack, members;
  int removed = 0, next = 0;
  auto at = [&](int p) -> float& { return disparity.ptr<float>(p / w)[p % w]; };
  for (int s = 0; s < w * h; ++s) {
    if (segment[static_cast<size_t>(s)] >= 0 || !std::isfinite(at(s))) continue;
    members.clear();
    stack.assign(1, s);
    segment[static_cast<size_t>(s)] = next;
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      members.push_back(p);
      const int x = p % w, y = p / w;
      const float v = at(p);
      const int nb[4] = {x > 0 ? p - 1 : -1, x + 1 < w ? p + 1 : -1, y > 0 ? p - w : -1,
                         y + 1 < h ? p + w : -1};
      for (int q : nb) {
        if (q < 0 || segment[static_cast<size_t>(q)] >= 0) continue;
        const float u = at(q);
        if (!std::isfinite(u) || std::abs(u - v) > max_diff) continue;
        segment[static_cast<size_t>(q)] = next;
        stack.push_back(q);
      }
    }
    ++next;
    if (static_cast<int>(members.size()) < max_size) {
      for (int p : members) at(p) = kNaN;
      removed += static_cast<int>(members.size());
    }
  }
  return removed;
}

void fill_gaps(cv::Mat& disparity) {
  check_map(disparity, "gap-fill");
  const int w = disparity.cols, h = disparity.rows;
  std::vector<char> row_has(static_cast<size_t>(h), 0);
  for (int y = 0; y < h; ++y) {
    float* d = disparity.ptr<float>(y);
    int x = 0;
    while (x < w) {
      if (std::isfinite(d[x])) {
        row_has[static_cast<size_t>(y)] = 1;
        ++x;
        continue;
      }
      const int start = x;
      while (x < w && !std::isfinite(d[x])) ++x;
      const float a = start > 0 ? d[start - 1] : kNaN;
      const float b = x < w ? d[x] : kNaN;
      float v = kNaN;
      if (std::isfinite(a) && std::isfinite(b))
        v = std::min(a, b);
      else if (std::isfinite(a))
        v = a;
      else if (std::isfinite(b))
        v = b;
      if (std::isfinite(v)) std::fill(d + start, d + x, v);
    }
  }
  // Rows without any valid pixel copy the nearest row that has one (above first).
  int last = -1;
  for (int y = 0; y < h; ++y) {
    if (row_has[static_cast<size_t>(y)]) {
      last = y;
      continue;
    }
    int src = last;
    if (src < 0) {
      for (int k = y + 1; k < h; ++k) {
        if (row_has[static_cast<size_t>(k)]) {
          src = k;
          break;
        }
      }
    }
    if (src >= 0) disparity.row(src).copyTo(disparity.row(y));
  }
}

cv::Mat bilateral_filter(const cv::Mat& disparity, int radius, double sigma_space,
                         double sigma_disparity) {
  check_map(disparity, "bilateral");
  check_argument(radius >= 0 && sigma_space > 0 && sigma_disparity > 0,
                 "bilateral filter needs radius >= 0 and sigmas > 0");
  cv::Mat out = disparity.clone();
  if (radius == 0) return out;
  const int w = disparity.cols, h = disparity.rows;
  std::vector<double> spatial(static_cast<size_t>((2 * radius + 1) * (2 * radius + 1)));
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx)
      spatial[static_cast<size_t>((dy + radius) * (2 * radius + 1) + dx + radius)] =
          std::exp(-(dx * dx + dy * dy) / (2 * sigma_space * sigma_space));
  const double inv2c = 1.0 / (2 * sigma_disparity * sigma_disparity);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float c = disparity.at<float>(y, x);
      if (!std::isfinite(c)) continue;
      double num = 0, den = 0;
      for (int dy = std::max(-radius, -y); dy <= std::min(radius, h - 1 - y); ++dy) {
        const float* row = disparity.ptr<float>(y + dy);
        for (int dx = std::max(-radius, -x); dx <= std::min(radius, w - 1 - x); ++dx) {
          const float v = row[x + dx];
          if (!std::isfinite(v)) continue;
          const double wgt =
              spatial[static_cast<size_t>((dy + radius) * (2 * radius + 1) + dx + radius)] *
              std::exp(-(v - c) * (v - c) * inv2c);
          num += wgt * v;
          den += wgt;
        }
      }
      out.at<float>(y, x) = static_cast<float>(num / den);
    }
  }
  return out;
}

}  // namespace onlinesurg::stereo

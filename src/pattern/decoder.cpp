#include "onlinesurg/pattern/decoder.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::pattern {

bool DecoderOptions::is_valid(std::string* why) const {
  if (!(alpha >= kMinDecoderAlpha && alpha <= 1.0))
    return invalid(why, detail::concat("alpha must be in [1/64, 1], got ", alpha));
  if (correction_radius < -1 || correction_radius > Codeword::kMaxBits) {
    return invalid(
        why, detail::concat("correction_radius must be in [-1, n²], got ", correction_radius));
  }
  if (threshold_window != 0 && (threshold_window < 3 || threshold_window % 2 == 0)) {
    return invalid(
        why, detail::concat("threshold_window must be 0 or odd >= 3, got ", threshold_window));
  }
  if (!(min_contrast >= 0.0 && min_contrast < 1.0)) {
    return invalid(why, detail::concat("min_contrast must be in [0, 1), got ", min_contrast));
  }
  if (!(max_rotation_deg >= 0.0 && max_rotation_deg <= 45.0)) {
    return invalid(why,
                   detail::concat("max_rotation_deg must be in [0, 45], got ", max_rotation_deg));
  }
  if (!(rotation_step_deg > 0.0 && rotation_step_deg <= 45.0)) {
    return invalid(why,
                   detail::concat("rotation_step_deg must be in (0, 45], got ", rotation_step_deg));
  }
  if (max_pixels < 1) return invalid(why, "max_pixels must be >= 1");
  if (min_coherent_neighbors < 0 || min_coherent_neighbors > 4) {
    return invalid(why, detail::concat("min_coherent_neighbors must be in [0, 4], got ",
                                       min_coherent_neighbors));
  }
  return true;
}

PatternDecoder::PatternDecoder(const Pattern& pattern, const DecoderOptions& options)
    : options_(options), n_(pattern.info.word_size) {
  check_options(options, "DecoderOptions");
  check_binary_cells(pattern.cells, "decoder pattern");
  check_word_size(n_, "pattern word_size");
  check_argument(pattern.cells.cols >= n_ && pattern.cells.rows >= n_,
                 "decoder: the pattern is smaller than its word");
  const int bits = n_ * n_;
  check_argument(options.correction_radius <= bits, "correction_radius must be <= n² = ", bits,
                 ", got ", options.correction_radius);
  radius_ = options.correction_radius >= 0 ? options.correction_radius
                                           : std::max(0, (pattern.info.min_distance - 1) / 2);
  pattern_cols_ = pattern.cells.cols - n_ + 1;
  const int pattern_rows = pattern.cells.rows - n_ + 1;
  const auto windows =
      static_cast<std::size_t>(pattern_cols_) * static_cast<std::size_t>(pattern_rows);
  index_ = make_index(options.index, bits, windows);
  for (int y = 0; y < pattern_rows; ++y) {
    for (int x = 0; x < pattern_cols_; ++x) {
      index_->insert(window_codeword(pattern.cells, x, y, n_), y * pattern_cols_ + x);
    }
  }
}

DecodeResult PatternDecoder::decode(const cv::Mat& image) const {
  DecodeResult result;
  DecodeWorkspace workspace;
  decode(image, result, workspace);
  return result;
}

void PatternDecoder::decode(const cv::Mat& image, DecodeResult& r, DecodeWorkspace& ws) const {
  check_argument(image.total() <= options_.max_pixels, "decode: the ", image.cols, "x", image.rows,
                 " image has ", image.total(),
                 " pixels, more than the limit DecoderOptions::max_pixels = ", options_.max_pixels);
  if (options_.max_rotation_deg <= 0.0) {
    decode_unrotated(image, r, ws);
    r.rotation_deg = 0.0;
    return;
  }
  Stopwatch clock;
  check_argument(!image.empty(), "decode: empty image");
  // Candidate angles 0, ±step, ±2·step, … ≤ max; the image is rotated back by each.
  std::vector<double> angles = {0.0};
  for (double a = options_.rotation_step_deg; a <= options_.max_rotation_deg + 1e-9;
       a += options_.rotation_step_deg) {
    angles.push_back(a);
    angles.push_back(-a);
  }
  const cv::Point2f centre((image.cols - 1) / 2.0F, (image.rows - 1) / 2.0F);
  DecodeResult trial;
  double best_angle = 0.0;
  std::size_t best = 0;
  bool have = false;
  for (const double a : angles) {
    const cv::Mat back = cv::getRotationMatrix2D(centre, -a, 1.0);
    cv::warpAffine(image, ws.rotated, back, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    decode_unrotated(ws.rotated, trial, ws);
    if (!have || trial.windows_decoded > best) {
      best = trial.windows_decoded;
      best_angle = a;
      std::swap(r, trial);
      have = true;
    }
  }
  // Back to the original image: maps by the inverse warp, window positions by the rotation.
  const cv::Mat forward = cv::getRotationMatrix2D(centre, best_angle, 1.0);
  std::swap(r.cells, ws.cells_rotated);
  std::swap(r.confidence, ws.confidence_rotated);
  cv::warpAffine(ws.cells_rotated, r.cells, forward, image.size(), cv::INTER_NEAREST,
                 cv::BORDER_CONSTANT, cv::Scalar(-1, -1));
  cv::warpAffine(ws.confidence_rotated, r.confidence, forward, image.size(), cv::INTER_NEAREST,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
  const auto* f = forward.ptr<double>(0);
  const auto* g = forward.ptr<double>(1);
  for (DecodedWindow& w : r.windows) {
    const double x = w.image_px.x;
    const double y = w.image_px.y;
    w.image_px = {static_cast<float>(f[0] * x + f[1] * y + f[2]),
                  static_cast<float>(g[0] * x + g[1] * y + g[2])};
  }
  r.rotation_deg = best_angle;
  r.seconds = clock.seconds();
}

namespace {

/// Phase 1: the image as CV_32F intensity in [0, 1] (grey from BGR, scaled by the depth's range).
const cv::Mat& to_intensity(const cv::Mat& image, DecodeWorkspace& ws) {
  const int depth = image.depth();
  check_argument(depth == CV_8U || depth == CV_16U || depth == CV_32F,
                 "decode: image must be CV_8U, CV_16U or CV_32F, got depth ", depth);
  check_argument(image.channels() == 1 || image.channels() == 3,
                 "decode: image must have 1 or 3 channels, got ", image.channels());
  cv::Mat gray = image;
  if (image.channels() == 3) {
    cv::cvtColor(image, ws.gray, cv::COLOR_BGR2GRAY);
    gray = ws.gray;
  }
  const double scale = depth == CV_8U ? 1.0 / 255.0 : depth == CV_16U ? 1.0 / 65535.0 : 1.0;
  gray.convertTo(ws.intensity, CV_32F, scale);
  if (depth == CV_32F)
    check_argument(cv::checkRange(ws.intensity), "decode: image contains NaN or Inf");
  return ws.intensity;
}

/// Phase 2: downsample to one pixel per pattern cell (3.39); at least one n×n window.
cv::Mat to_cell_grid(const cv::Mat& image, const cv::Mat& intensity, double alpha, int n,
                     DecodeWorkspace& ws) {
  const int grid_w = std::max(1, static_cast<int>(std::lround(image.cols * alpha)));
  const int grid_h = std::max(1, static_cast<int>(std::lround(image.rows * alpha)));
  cv::Mat grid = intensity;
  if (grid_w != image.cols || grid_h != image.rows) {
    cv::resize(intensity, ws.grid, {grid_w, grid_h}, 0, 0, cv::INTER_AREA);
    grid = ws.grid;
  }
  check_argument(grid_w >= n && grid_h >= n, "decode: the ", image.cols, "x", image.rows,
                 " image at alpha ", alpha, " is ", grid_w, "x", grid_h, ", smaller than one ", n,
                 "x", n, " window");
  return grid;
}

/// Phase 3: dynamic threshold (above the local mean = lit; low local contrast = unknown) into
/// `binary` (0, 128 unknown, 255) and the row codes: n cells starting at x as bits (ws.code), and
/// whether any of them is unknown (ws.unknown).
void threshold_row_codes(const cv::Mat& grid, int n, int window, double min_contrast,
                         cv::Mat& binary, DecodeWorkspace& ws) {
  const int grid_w = grid.cols;
  const int grid_h = grid.rows;
  cv::Mat& mean = ws.mean;
  cv::Mat& mean_sq = ws.mean_sq;
  cv::blur(grid, mean, {window, window}, {-1, -1}, cv::BORDER_REFLECT);
  cv::multiply(grid, grid, ws.squared);
  cv::blur(ws.squared, mean_sq, {window, window}, {-1, -1}, cv::BORDER_REFLECT);
  binary.create(grid_h, grid_w, CV_8UC1);
  const float min_var = static_cast<float>(min_contrast * min_contrast);
  std::vector<std::uint32_t>& code = ws.code;
  code.assign(static_cast<std::size_t>(grid_w) * static_cast<std::size_t>(grid_h), 0);
  std::vector<std::uint8_t>& unknown = ws.unknown;
  unknown.assign(code.size(), 0);
  std::vector<std::uint8_t>& bit_row = ws.bit_row;
  bit_row.resize(static_cast<std::size_t>(grid_w));
  std::vector<std::uint8_t>& unknown_row = ws.unknown_row;
  unknown_row.resize(static_cast<std::size_t>(grid_w));
  for (int y = 0; y < grid_h; ++y) {
    const float* g = grid.ptr<float>(y);
    const float* m = mean.ptr<float>(y);
    const float* m2 = mean_sq.ptr<float>(y);
    auto* b = binary.ptr<std::uint8_t>(y);
    for (int x = 0; x < grid_w; ++x) {
      const bool flat = m2[x] - m[x] * m[x] < min_var;
      const bool lit = g[x] > m[x];
      bit_row[static_cast<std::size_t>(x)] = lit ? 1 : 0;
      unknown_row[static_cast<std::size_t>(x)] = flat ? 1 : 0;
      b[x] = flat ? 128 : (lit ? 255 : 0);
    }
    for (int x = 0; x + n <= grid_w; ++x) {
      std::uint32_t c = 0;
      std::uint8_t u = 0;
      for (int i = 0; i < n; ++i) {
        c |= static_cast<std::uint32_t>(bit_row[static_cast<std::size_t>(x + i)]) << i;
        u |= unknown_row[static_cast<std::size_t>(x + i)];
      }
      const std::size_t k = static_cast<std::size_t>(y) * static_cast<std::size_t>(grid_w) +
                            static_cast<std::size_t>(x);
      code[k] = c;
      unknown[k] = u;
    }
  }
}

/// Phase 4: looks every cols×rows window without unknown cells up within `radius` (ws.match,
/// ws.distance); returns how many matched.
std::size_t match_windows(int grid_w, int n, int cols, int rows, const CodewordIndex& index,
                          int radius, DecodeWorkspace& ws) {
  const std::vector<std::uint32_t>& code = ws.code;
  const std::vector<std::uint8_t>& unknown = ws.unknown;
  std::vector<std::int32_t>& match = ws.match;
  match.assign(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows), -1);
  std::vector<std::uint8_t>& distance = ws.distance;
  distance.assign(match.size(), 0);
  std::size_t matched = 0;
  Codeword word(n * n);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      bool skip = false;
      for (int j = 0; j < n && !skip; ++j) {
        const std::size_t k = static_cast<std::size_t>(y + j) * static_cast<std::size_t>(grid_w) +
                              static_cast<std::size_t>(x);
        skip = unknown[k] != 0;
        word.set_bits(j * n, n, code[k]);
      }
      if (skip) continue;
      const std::optional<IndexMatch> found = index.nearest(word, radius);
      if (!found) continue;
      const std::size_t w = static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) +
                            static_cast<std::size_t>(x);
      match[w] = found->id;
      distance[w] = static_cast<std::uint8_t>(found->distance);
      ++matched;
    }
  }
  return matched;
}

/// How a window at (x, y) of a cols×rows match map agrees with its 4-neighbours.
struct Coherence {
  int coherent = 0;   ///< neighbours decoded to the neighbouring pattern window
  int available = 0;  ///< neighbours inside the map
};

Coherence window_coherence(const std::vector<std::int32_t>& match, int x, int y, int cols, int rows,
                           int px, int py, int pattern_cols) {
  Coherence out;
  constexpr int kDx[4] = {-1, 1, 0, 0};
  constexpr int kDy[4] = {0, 0, -1, 1};
  for (int k = 0; k < 4; ++k) {
    const int qx = x + kDx[k];
    const int qy = y + kDy[k];
    if (qx < 0 || qy < 0 || qx >= cols || qy >= rows) continue;
    ++out.available;
    const std::int32_t other = match[static_cast<std::size_t>(qy) * static_cast<std::size_t>(cols) +
                                     static_cast<std::size_t>(qx)];
    if (other >= 0 && other % pattern_cols == px + kDx[k] && other / pattern_cols == py + kDy[k])
      ++out.coherent;
  }
  return out;
}

/// The parts of the decoder a window's acceptance depends on.
struct WindowRule {
  int n, pattern_cols, radius, min_coherent;
  double ax, ay;  // grid pixels per image pixel
};

/// Phase 5: keeps the matched windows with enough coherent neighbours (r.windows, r.grid_cells,
/// ws.grid_confidence at decoding resolution).
void keep_coherent_windows(int grid_w, int grid_h, int cols, int rows, const WindowRule& rule,
                           DecodeResult& r, DecodeWorkspace& ws) {
  const int h = rule.n / 2;
  r.grid_cells.create(grid_h, grid_w, CV_32SC2);
  r.grid_cells.setTo(cv::Scalar(-1, -1));
  cv::Mat& grid_conf = ws.grid_confidence;
  grid_conf.create(grid_h, grid_w, CV_32FC1);
  grid_conf.setTo(cv::Scalar(0));
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const std::size_t w = static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) +
                            static_cast<std::size_t>(x);
      const std::int32_t id = ws.match[w];
      if (id < 0) continue;
      const int px = id % rule.pattern_cols;
      const int py = id / rule.pattern_cols;
      const Coherence c = window_coherence(ws.match, x, y, cols, rows, px, py, rule.pattern_cols);
      if (c.coherent < rule.min_coherent) continue;
      DecodedWindow d;
      d.grid = {x + h, y + h};
      d.cell = {px + h, py + h};
      d.image_px = {static_cast<float>((d.grid.x + 0.5) / rule.ax - 0.5),
                    static_cast<float>((d.grid.y + 0.5) / rule.ay - 0.5)};
      d.distance = ws.distance[w];
      d.coherent_neighbors = c.coherent;
      d.confidence = static_cast<float>((rule.radius + 1.0 - d.distance) / (rule.radius + 1.0) *
                                        c.coherent / std::max(c.available, 1));
      r.grid_cells.at<cv::Vec2i>(d.grid.y, d.grid.x) = {d.cell.x, d.cell.y};
      grid_conf.at<float>(d.grid.y, d.grid.x) = d.confidence;
      r.windows.push_back(d);
    }
  }
}

/// Phase 6: camera resolution; every pixel takes the decoding pixel it falls in.
void upsample_to_camera(int image_rows, int image_cols, double ax, double ay, DecodeResult& r,
                        DecodeWorkspace& ws) {
  const int grid_w = r.grid_cells.cols;
  const int grid_h = r.grid_cells.rows;
  r.cells.create(image_rows, image_cols, CV_32SC2);
  r.confidence.create(image_rows, image_cols, CV_32FC1);
  std::vector<int>& gx_of = ws.grid_x;
  gx_of.resize(static_cast<std::size_t>(image_cols));
  for (int u = 0; u < image_cols; ++u) {
    gx_of[static_cast<std::size_t>(u)] = std::min(grid_w - 1, static_cast<int>((u + 0.5) * ax));
  }
  for (int v = 0; v < image_rows; ++v) {
    const int gy = std::min(grid_h - 1, static_cast<int>((v + 0.5) * ay));
    const auto* gc = r.grid_cells.ptr<cv::Vec2i>(gy);
    const float* gf = ws.grid_confidence.ptr<float>(gy);
    auto* c = r.cells.ptr<cv::Vec2i>(v);
    float* f = r.confidence.ptr<float>(v);
    for (int u = 0; u < image_cols; ++u) {
      const int gx = gx_of[static_cast<std::size_t>(u)];
      c[u] = gc[gx];
      f[u] = gf[gx];
    }
  }
}

}  // namespace

void PatternDecoder::decode_unrotated(const cv::Mat& image, DecodeResult& r,
                                      DecodeWorkspace& ws) const {
  Stopwatch clock;
  check_argument(!image.empty(), "decode: empty image");
  const cv::Mat& intensity = to_intensity(image, ws);
  const int n = n_;
  const cv::Mat grid = to_cell_grid(image, intensity, options_.alpha, n, ws);
  const int grid_w = grid.cols;
  const int grid_h = grid.rows;
  const int window = options_.threshold_window > 0 ? options_.threshold_window : 2 * n + 1;
  r.windows.clear();
  r.correction_radius = radius_;
  threshold_row_codes(grid, n, window, options_.min_contrast, r.binary, ws);

  const int cols = grid_w - n + 1;
  const int rows = grid_h - n + 1;
  r.windows_total = static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows);
  r.windows_matched = match_windows(grid_w, n, cols, rows, *index_, radius_, ws);

  // Coherence: a neighbouring window must decode to the neighbouring pattern window.
  const WindowRule rule{.n = n,
                        .pattern_cols = pattern_cols_,
                        .radius = radius_,
                        .min_coherent = options_.min_coherent_neighbors,
                        .ax = static_cast<double>(grid_w) / image.cols,
                        .ay = static_cast<double>(grid_h) / image.rows};
  keep_coherent_windows(grid_w, grid_h, cols, rows, rule, r, ws);
  r.windows_decoded = r.windows.size();
  upsample_to_camera(image.rows, image.cols, rule.ax, rule.ay, r, ws);
  r.seconds = clock.seconds();
}

DecodeResult decode(const cv::Mat& image, const Pattern& pattern, const DecoderOptions& options) {
  return PatternDecoder(pattern, options).decode(image);
}

}  // namespace onlinesurg::pattern

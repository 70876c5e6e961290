#include "onlinesurg/pattern/phase_decoding.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::pattern {

DecodeResult decode_all_phases(const PatternDecoder& decoder, const cv::Mat& image) {
  const double alpha = decoder.options().alpha;
  const int k = static_cast<int>(std::lround(1.0 / alpha));
  check_argument(k >= 1 && std::abs(alpha * k - 1.0) < 1e-6,
                 "decode_all_phases: alpha must be 1/k for an integer k, got ", alpha);
  check_argument(!image.empty(), "decode_all_phases: empty image");
  // An image smaller than one block has no phase: refuse it as decode() does, not 0 windows.
  if (image.cols < k || image.rows < k) return decoder.decode(image);
  const Stopwatch clock;
  DecodeResult merged;
  merged.cells = cv::Mat(image.rows, image.cols, CV_32SC2, cv::Scalar(-1, -1));
  merged.confidence = cv::Mat(image.rows, image.cols, CV_32FC1, cv::Scalar(0));
  merged.correction_radius = decoder.correction_radius();
  std::unordered_map<long long, DecodedWindow> best;  // pattern cell → most confident window
  const auto key = [](cv::Point c) { return (static_cast<long long>(c.y) << 32) + c.x; };
  for (int dy = 0; dy < k; ++dy) {
    for (int dx = 0; dx < k; ++dx) {
      // Whole blocks only, so every phase samples at exactly α.
      const int w = (image.cols - dx) / k * k;
      const int h = (image.rows - dy) / k * k;
      if (w <= 0 || h <= 0) continue;
      const cv::Rect roi(dx, dy, w, h);
      const DecodeResult r = decoder.decode(image(roi));
      merged.windows_total += r.windows_total;
      merged.windows_matched += r.windows_matched;
      if (dx == 0 && dy == 0) {
        merged.grid_cells = r.grid_cells;
        merged.binary = r.binary;
      }
      for (int v = 0; v < h; ++v) {
        const auto* cells = r.cells.ptr<cv::Vec2i>(v);
        const float* conf = r.confidence.ptr<float>(v);
        auto* out_cells = merged.cells.ptr<cv::Vec2i>(v + dy) + dx;
        float* out_conf = merged.confidence.ptr<float>(v + dy) + dx;
        for (int u = 0; u < w; ++u) {
          if (conf[u] > out_conf[u]) {
            out_conf[u] = conf[u];
            out_cells[u] = cells[u];
          }
        }
      }
      for (DecodedWindow window : r.windows) {
        window.image_px.x += static_cast<float>(dx);
        window.image_px.y += static_cast<float>(dy);
        const auto [it, inserted] = best.try_emplace(key(window.cell), window);
        if (!inserted && window.confidence > it->second.confidence) it->second = window;
      }
    }
  }
  merged.windows.reserve(best.size());
  for (const auto& [cell_key, window] : best) merged.windows.push_back(window);
  // Deterministic order: by pattern cell, row-major.
  std::sort(merged.windows.begin(), merged.windows.end(),
            [](const DecodedWindow& a, const DecodedWindow& b) {
              return a.cell.y != b.cell.y ? a.cell.y < b.cell.y : a.cell.x < b.cell.x;
            });
  merged.windows_decoded = merged.windows.size();
  merged.seconds = clock.seconds();
  return merged;
}

}  // namespace onlinesurg::pattern

#include "onlinesurg/stereo/pattern_gcps.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/pattern/phase_decoding.hpp"

namespace onlinesurg::stereo {

bool PatternGcpOptions::is_valid(std::string* why) const {
  std::ostringstream m;
  std::string decoder_why;
  if (!decoder.is_valid(&decoder_why)) m << "decoder: " << decoder_why << "; ";
  if (!(max_row_offset >= 0.0 && std::isfinite(max_row_offset)))
    m << "max_row_offset must be >= 0; ";
  if (!(std::isfinite(min_disparity) && std::isfinite(max_disparity) &&
        max_disparity > min_disparity))
    m << "need finite min_disparity < max_disparity; ";
  const std::string text = m.str();
  if (why != nullptr) *why = text;
  return text.empty();
}

PatternGcpResult gcps_from_pattern(const cv::Mat& left_rectified, const cv::Mat& right_rectified,
                                   const pattern::Pattern& pattern,
                                   const PatternGcpOptions& options) {
  std::string why;
  check_argument(options.is_valid(&why), "gcps_from_pattern: ", why);
  check_argument(!left_rectified.empty() && !right_rectified.empty(),
                 "gcps_from_pattern: empty image");
  check_argument(left_rectified.size() == right_rectified.size(),
                 "gcps_from_pattern: left and right images differ in size");
  const Stopwatch clock;
  const pattern::PatternDecoder decoder(pattern, options.decoder);
  const auto decode = [&](const cv::Mat& image) {
    return options.all_phases ? pattern::decode_all_phases(decoder, image) : decoder.decode(image);
  };
  const pattern::DecodeResult left = decode(left_rectified);
  const pattern::DecodeResult right = decode(right_rectified);

  PatternGcpResult out;
  out.left_windows = left.windows.size();
  out.right_windows = right.windows.size();
  const auto key = [](cv::Point c) { return (static_cast<long long>(c.y) << 32) + c.x; };
  std::unordered_map<long long, const pattern::DecodedWindow*> in_right;
  for (const pattern::DecodedWindow& w : right.windows) {
    // A cell decoded twice in one image (possible with one phase only) is ambiguous: drop it.
    const auto [it, inserted] = in_right.try_emplace(key(w.cell), &w);
    if (!inserted) it->second = nullptr;
  }
  for (const pattern::DecodedWindow& l : left.windows) {
    const auto it = in_right.find(key(l.cell));
    if (it == in_right.end() || it->second == nullptr) continue;
    const pattern::DecodedWindow& r = *it->second;
    ++out.common_cells;
    if (std::abs(l.image_px.y - r.image_px.y) > options.max_row_offset) {
      ++out.rejected_rows;
      continue;
    }
    const double confidence = std::min(l.confidence, r.confidence);
    if (!(confidence > 0.0)) continue;
    const double d = static_cast<double>(l.image_px.x) - r.image_px.x;
    if (d < options.min_disparity || d > options.max_disparity) {
      ++out.rejected_range;
      continue;
    }
    out.gcps.push_back(
        {.x = l.image_px.x, .y = l.image_px.y, .disparity = d, .confidence = confidence});
  }
  out.seconds = clock.seconds();
  return out;
}

}  // namespace onlinesurg::stereo

#pragma once
/// Decoding at every sampling phase. The decoder downsamples the camera image by α in fixed blocks
/// of 1/α pixels; where the imaged cell borders fall inside a block (the phase drifts across the
/// image with depth, lens distortion and the projector offset) the block mixes two cells and its
/// bit is unreliable, which leaves bands of undecoded windows (Fig. 3.19). Decoding the image again
/// shifted by every whole-pixel offset below 1/α and keeping, per camera pixel and per pattern
/// cell, the most confident decoding recovers those bands at k² times the cost (k = 1/α).
///
/// Usage:
///   const pattern::PatternDecoder decoder(p, {.alpha = 0.5});
///   const pattern::DecodeResult r = pattern::decode_all_phases(decoder, camera_image);

#include <opencv2/core.hpp>

#include "onlinesurg/pattern/decoder.hpp"

namespace onlinesurg::pattern {

/// Decodes `image` at the k² whole-pixel phases (k = round(1/α); α must be 1/k within 1e-6, else
/// InvalidArgument) and merges them: `cells`/`confidence` take, per camera pixel, the most
/// confident phase; `windows` holds one entry per pattern cell (the most confident); `grid_cells`
/// and `binary` are those of phase (0, 0); `windows_total` and `windows_matched` are summed over
/// the phases, `windows_decoded` = windows.size(). With α = 1 this equals decoder.decode(image).
[[nodiscard]] DecodeResult decode_all_phases(const PatternDecoder& decoder, const cv::Mat& image);

}  // namespace onlinesurg::pattern

#pragma once
/// Decoder of the projected pattern (Sec. 3.3.5 "GCPs", Table 3.3): camera image → downsample by
/// the projector/camera ratio α (3.39) → dynamic (local mean) threshold → every n×n window looked
/// up within the correction radius t = ⌊(d−1)/2⌋ (Algorithm 1 with dist = t, ERRATA) → coherence
/// check (neighbouring windows must decode to neighbouring pattern cells; isolated decodings are
/// rejected) → per-pixel pattern-cell map with a confidence.
///
/// Usage (stereo GCPs):
///   const pattern::Pattern p = pattern::read_pattern("data/pattern/pattern_125_7_8.png");
///   const pattern::DecodeResult r = pattern::decode(camera_image, p, {.alpha = 0.5});
///   // r.cells.at<cv::Vec2i>(v, u) = (cell x, cell y) of the pattern, or (-1, -1);
///   // r.confidence.at<float>(v, u) in (0, 1], 0 where invalid.
/// Use PatternDecoder to decode many frames with one index.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/pattern/codeword_index.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"

namespace onlinesurg::pattern {

/// Smallest α accepted: 1/64 (one pattern cell over 64 camera px). Below, decode_all_phases would
/// run (1/α)² phases (1e-9: forever) and a pattern cell is larger than any real camera sees it.
inline constexpr double kMinDecoderAlpha = 1.0 / 64.0;

struct DecoderOptions {
  /// α = projector resolution / camera resolution (3.39); default 0.5 (125-cell pattern, 250-px
  /// NanEye). The image is resized by α (area averaging) so one pixel covers one pattern cell;
  /// range [kMinDecoderAlpha = 1/64, 1].
  double alpha = 0.5;
  /// Correction radius; default -1 = t = ⌊(d−1)/2⌋ of the pattern; range [-1, n²].
  int correction_radius = -1;
  /// Side of the local-mean threshold window in decoding pixels; default 0 = 2n+1; else odd ≥ 3.
  int threshold_window = 0;
  /// Local standard deviation (intensity on [0, 1]) below which cells count as unknown and their
  /// windows are not decoded (shadow, flat regions); default 0.02; range [0, 1).
  double min_contrast = 0.02;
  /// Coherent 4-neighbours a decoded window needs to be kept; default 1; range [0, 4].
  int min_coherent_neighbors = 1;
  /// Rotation search (beyond the text, where ~3° already breaks decoding): when > 0, the image is
  /// also decoded rotated by ±rotation_step_deg, ±2·rotation_step_deg, … up to this angle about its
  /// centre, and the angle decoding the most windows is kept (all maps are returned in the
  /// original image's coordinates). Default 0 = off (one decode); range [0, 45] degrees.
  double max_rotation_deg = 0.0;
  /// Step of the rotation search; default 1.5 degrees; range (0, 45].
  double rotation_step_deg = 1.5;
  /// Index used for the lookups; default multi-index hash (fastest at radius t, see bench).
  IndexKind index = IndexKind::kMultiIndexHash;
  /// Memory budget: camera pixels decode() accepts, checked before anything is allocated (the
  /// maps cost about 30 bytes per pixel). Default 40,000,000 px (≈ 1.2 GB, the default
  /// InputLimits::max_image_pixels); range ≥ 1.
  std::uint64_t max_pixels = 40'000'000;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// One decoded window (a ground-control point).
struct DecodedWindow {
  cv::Point2f image_px;        ///< camera-image position of the window centre, px
  cv::Point grid;              ///< window centre in the decoding (downsampled) image
  cv::Point cell;              ///< pattern cell at the window centre
  int distance = 0;            ///< Hamming distance of the observed word to the pattern word
  int coherent_neighbors = 0;  ///< 4-neighbour windows decoded to the neighbouring cells
  float confidence = 0.0F;     ///< (t+1−distance)/(t+1) · coherent/available neighbours
};

struct DecodeResult {
  cv::Mat cells;       ///< CV_32SC2, camera resolution: (cell x, cell y), (-1, -1) = not decoded
  cv::Mat confidence;  ///< CV_32FC1, camera resolution: confidence in (0, 1], 0 = not decoded
  cv::Mat grid_cells;  ///< CV_32SC2 at decoding resolution (image · α), window centres only
  cv::Mat binary;      ///< CV_8UC1 at decoding resolution: 0 / 255 thresholded, 128 = unknown
  std::vector<DecodedWindow> windows;  ///< decoded windows after the coherence check
  std::size_t windows_total = 0;       ///< windows of the decoding image
  std::size_t windows_matched = 0;     ///< found within radius t (before the coherence check)
  std::size_t windows_decoded = 0;     ///< kept after the coherence check (= windows.size())
  int correction_radius = 0;           ///< t used
  /// Rotation of the pattern in the image found by the rotation search, degrees counter-clockwise
  /// (OpenCV's getRotationMatrix2D convention); 0 without the search. grid_cells and binary are
  /// then at decoding resolution of the image rotated back by this angle.
  double rotation_deg = 0.0;
  double seconds = 0.0;
};

/// Scratch buffers of PatternDecoder::decode, reused between frames (one per thread): after the
/// first frame of a size, decoding allocates nothing.
struct DecodeWorkspace {
  cv::Mat gray, intensity, grid, mean, mean_sq, squared, grid_confidence;
  std::vector<std::uint32_t> code;    // row codes of n cells
  std::vector<std::uint8_t> unknown;  // any of those n cells of low contrast
  std::vector<std::uint8_t> bit_row, unknown_row;
  std::vector<std::int32_t> match;     // pattern window id per image window, -1 = none
  std::vector<std::uint8_t> distance;  // its Hamming distance
  std::vector<int> grid_x;             // camera column -> decoding column
  cv::Mat rotated;                     // rotation search: the image rotated back
  cv::Mat cells_rotated, confidence_rotated;
};

/// Decodes camera images against one pattern; builds the codeword index once.
/// Thread safety: decode() is const and may run concurrently.
class PatternDecoder {
 public:
  /// Throws InvalidArgument for invalid options or a pattern that is not binary or disagrees with
  /// its info.
  PatternDecoder(const Pattern& pattern, const DecoderOptions& options = {});
  /// Decodes a CV_8U, CV_16U or CV_32F image (1 or 3 channels; float in [0, 1]). Throws
  /// InvalidArgument for an empty image, another type, NaN/Inf, more pixels than max_pixels, or an
  /// image smaller than one window after downsampling. A frame without decodable windows is a
  /// normal result (counts 0).
  [[nodiscard]] DecodeResult decode(const cv::Mat& image) const;
  /// The same into `result`, reusing its matrices and vectors and `workspace` (the allocation-free
  /// path for video): identical results to decode(image). The matrices of `result` are
  /// overwritten in place, so headers copied from an earlier result see the new frame (clone() to
  /// keep one).
  void decode(const cv::Mat& image, DecodeResult& result, DecodeWorkspace& workspace) const;
  [[nodiscard]] int correction_radius() const { return radius_; }
  [[nodiscard]] const DecoderOptions& options() const { return options_; }

 private:
  void decode_unrotated(const cv::Mat& image, DecodeResult& result,
                        DecodeWorkspace& workspace) const;
  DecoderOptions options_;
  int n_;
  int pattern_cols_;  // windows per pattern row
  int radius_;
  std::unique_ptr<CodewordIndex> index_;
};

/// One-shot decoding (builds the index on every call).
[[nodiscard]] DecodeResult decode(const cv::Mat& image, const Pattern& pattern,
                                  const DecoderOptions& options = {});

}  // namespace onlinesurg::pattern

#pragma once
/// Pattern files: the pattern as a PNG with one pixel per cell (0 = dark, 255 = lit) plus a JSON
/// sidecar next to it (`pattern.png` → `pattern.json`) holding n, d, seed, size, the achieved
/// distance, the generator version and a checksum of the cells. Reading checks one against the
/// other.

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

namespace onlinesurg::pattern {

/// Version string written to sidecars by this library's generator.
inline constexpr const char* kGeneratorVersion = "onlinesurg-pattern-1";
/// Version string of the pseudo-random array method (GeneratorMethod::kPseudoRandomArray).
inline constexpr const char* kPseudoRandomArrayVersion = "onlinesurg-pattern-prarray-1";

/// What the sidecar records about a pattern.
struct PatternInfo {
  int width = 0;                   ///< cells
  int height = 0;                  ///< cells
  int word_size = 0;               ///< n (words are n×n cells)
  int min_distance = 0;            ///< d the pattern was generated for (every pair ≥ d)
  int achieved_min_distance = -1;  ///< exact minimum pairwise distance, -1 = not measured
  std::uint64_t seed = 0;          ///< generator seed
  std::string generator = kGeneratorVersion;  ///< generator name and version
};

/// A binary pattern: `cells` is CV_8UC1, one pixel per cell, values 0 and 255 only.
struct Pattern {
  cv::Mat cells;
  PatternInfo info;
};

/// The sidecar path of a pattern PNG: same folder and stem, extension `.json`.
[[nodiscard]] std::filesystem::path sidecar_path(const std::filesystem::path& png);

/// FNV-1a 64-bit hash of the cells (row-major, set = 1) as 16 hex digits.
[[nodiscard]] std::string cells_checksum(const cv::Mat& cells);

/// Throws InvalidArgument unless `cells` is a non-empty CV_8UC1 image of 0 and 255 only.
void check_binary_cells(const cv::Mat& cells, const std::string& what = "pattern");

/// Writes the PNG and its sidecar atomically (each file). Throws InvalidArgument for a non-binary
/// image or info that disagrees with it, IoError when writing fails.
void write_pattern(const std::filesystem::path& png, const Pattern& pattern);

/// Reads a pattern PNG and its sidecar; throws InputError when either is missing or malformed, the
/// image is not binary or not one channel, or the sidecar disagrees with the image (size, word
/// size, checksum). This is the entry point for the simulator and the stereo component.
[[nodiscard]] Pattern read_pattern(const std::filesystem::path& png);

/// Reads only the PNG (no sidecar) as CV_8UC1 0/255 cells; a grey image with values other than
/// 0/255 is an InputError.
[[nodiscard]] cv::Mat read_pattern_cells(const std::filesystem::path& png);

/// The sidecar as JSON (what write_pattern stores).
[[nodiscard]] std::string pattern_info_json(const Pattern& pattern);

}  // namespace onlinesurg::pattern

#pragma once
/// Images: loading with clear errors, atomic writing, PFM float maps, colour maps for pictures.

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace onlinesurg::io {

enum class ImageMode {
  kUnchanged,  ///< as stored (8/16 bit, 1/3/4 channels)
  kGray,       ///< converted to one channel, depth kept
  kColor,      ///< converted to 3 channels BGR, depth kept
};

/// Reads an image; throws InputError naming the file when it is missing, corrupt, empty or larger
/// than input_limits() (max_image_side, max_image_pixels: checked on the header before decoding).
[[nodiscard]] cv::Mat read_image(const std::filesystem::path& path,
                                 ImageMode mode = ImageMode::kUnchanged);
/// Decodes an encoded image held in memory, as read_image; `source` names the origin in errors.
/// Only PNG, JPEG, TIFF, BMP and PNM are decoded (formats whose header is checked first).
[[nodiscard]] cv::Mat decode_image(std::string_view bytes, const std::string& source,
                                   ImageMode mode = ImageMode::kUnchanged);

/// Width and height stated by an image header, in px.
struct ImageHeaderSize {
  std::uint64_t width = 0;
  std::uint64_t height = 0;
};
/// The size a PNG, JPEG, BMP, PNM or TIFF header states, read without decoding (nullopt for
/// other formats or a header too short to tell).
[[nodiscard]] std::optional<ImageHeaderSize> peek_image_size(std::string_view bytes);
/// Throws InputError naming `source` when width or height exceeds max_image_side or their
/// product max_image_pixels (input_limits()).
void check_image_size(std::uint64_t width, std::uint64_t height, const std::string& source);
/// Encodes by the file's extension (.png, .jpg, .tif, .pfm) and writes atomically.
void write_image(const std::filesystem::path& path, const cv::Mat& image);

/// Reads a PFM (Portable Float Map, "Pf" grey or "PF" colour, either endianness) as CV_32FC1/3,
/// top row first. Throws InputError on a malformed header or truncated data.
[[nodiscard]] cv::Mat read_pfm(const std::filesystem::path& path);
/// Parses PFM bytes held in memory, as read_pfm; the header's size is checked against
/// input_limits() and the data length before anything is allocated.
[[nodiscard]] cv::Mat parse_pfm(std::string_view bytes, const std::string& source);
/// Encodes CV_32FC1/CV_32FC3 as little-endian PFM (bottom row first, as the format says).
[[nodiscard]] std::string encode_pfm(const cv::Mat& image);
/// Writes a PFM atomically.
void write_pfm(const std::filesystem::path& path, const cv::Mat& image);

/// Colour-maps a float map (e.g. disparity) into CV_8UC3 with OpenCV's TURBO map over
/// [lo, hi]; NaN/Inf pixels are black. lo >= hi picks the finite min/max.
[[nodiscard]] cv::Mat colorize(const cv::Mat& values, double lo = 0.0, double hi = 0.0);
/// colorize() plus a labelled colour bar on the right (`label` e.g. "disparity [px]").
[[nodiscard]] cv::Mat colorize_with_legend(const cv::Mat& values, const std::string& label,
                                           double lo = 0.0, double hi = 0.0);

}  // namespace onlinesurg::io

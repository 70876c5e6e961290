#include "onlinesurg/io/image.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::io {
namespace fs = std::filesystem;

namespace {

/// OpenCV checks its own pixel limit (env OPENCV_IO_MAX_IMAGE_PIXELS, read once) after a decoder
/// read the header; set it from our limit for the formats peek_image_size does not know, unless
/// the user set it.
void limit_opencv_decoders() {
  static const bool once = [] {
    const std::string pixels = std::to_string(input_limits().max_image_pixels);
    ::setenv("OPENCV_IO_MAX_IMAGE_PIXELS", pixels.c_str(), 0);
    return true;
  }();
  static_cast<void>(once);
}

}  // namespace

void check_image_size(std::uint64_t width, std::uint64_t height, const std::string& source) {
  const InputLimits& limits = input_limits();
  const auto side = static_cast<std::uint64_t>(limits.max_image_side);
  check_limit(width, side, source, "image width", "max_image_side");
  check_limit(height, side, source, "image height", "max_image_side");
  check_limit(width * height, limits.max_image_pixels, source, "image pixels", "max_image_pixels");
}

cv::Mat decode_image(std::string_view bytes, const std::string& source, ImageMode mode) {
  if (bytes.empty()) throw InputError(source, "file is empty, expected an image");
  // Only formats whose header we read go to OpenCV: its other decoders (DICOM through GDCM,
  // JPEG 2000, ...) are attack surface nobody here needs, and GDCM aborts the process on a
  // malformed file (fuzzer finding).
  const auto size = peek_image_size(bytes);
  if (!size) {
    throw InputError(source,
                     "not a PNG, JPEG, TIFF, BMP or PNM image (or its header is cut short)");
  }
  check_image_size(size->width, size->height, source);
  limit_opencv_decoders();
  check_limit(bytes.size(), static_cast<std::uint64_t>(std::numeric_limits<int>::max()), source,
              "image bytes", "max_file_bytes (OpenCV decodes at most 2^31 - 1 bytes)");
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
  int flags = cv::IMREAD_UNCHANGED;
  if (mode == ImageMode::kGray) flags = cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH;
  if (mode == ImageMode::kColor) flags = cv::IMREAD_COLOR | cv::IMREAD_ANYDEPTH;
  cv::Mat image;
  try {
    image = cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {
    throw InputError(source, std::string("cannot decode image: ") + e.what());
  }
  if (image.empty())
    throw InputError(source, "not a readable image (corrupt or unsupported format)");
  check_image_size(static_cast<std::uint64_t>(image.cols), static_cast<std::uint64_t>(image.rows),
                   source);
  return image;
}

cv::Mat read_image(const fs::path& path, ImageMode mode) {
  if (path.extension() == ".pfm") return read_pfm(path);
  return decode_image(read_file(path), path.string(), mode);
}

void write_image(const fs::path& path, const cv::Mat& image) {
  check_argument(!image.empty(), "write_image: image for '", path.string(), "' is empty");
  if (path.extension() == ".pfm") {
    write_pfm(path, image);
    return;
  }
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(path.extension().string(), image, bytes);
  } catch (const cv::Exception& e) {
    throw InvalidArgument("cannot encode '" + path.string() + "': " + e.what());
  }
  if (!ok) throw InvalidArgument("cannot encode '" + path.string() + "' in this format");
  write_file_atomic(path,
                    std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

cv::Mat parse_pfm(std::string_view bytes, const std::string& source) {
  std::istringstream header(std::string(bytes.substr(0, std::min<std::size_t>(bytes.size(), 256))));
  std::string magic;
  long long width = 0;
  long long height = 0;
  double scale = 0.0;
  header >> magic >> width >> height >> scale;
  if (!header || (magic != "Pf" && magic != "PF")) {
    throw InputError(source, "not a PFM file (expected 'Pf' or 'PF' header)");
  }
  if (width <= 0 || height <= 0 || scale == 0.0 || !std::isfinite(scale)) {
    throw InputError(source, "PFM header has invalid size or scale");
  }
  check_image_size(static_cast<std::uint64_t>(width), static_cast<std::uint64_t>(height), source);
  // The single whitespace byte after the scale; without it (end of file) tellg() would be -1.
  if (header.get() == std::char_traits<char>::eof() || header.tellg() < 0)
    throw InputError(source, "PFM data truncated: nothing after the header");
  const int channels = magic == "PF" ? 3 : 1;
  const auto offset = static_cast<std::size_t>(header.tellg());
  const std::size_t needed = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                             static_cast<std::size_t>(channels) * sizeof(float);
  if (bytes.size() < offset + needed) {
    throw InputError(source, "PFM data truncated: " + std::to_string(bytes.size() - offset) +
                                 " bytes, expected " + std::to_string(needed));
  }
  const bool little = scale < 0.0;
  const bool swap = little != (std::endian::native == std::endian::little);
  cv::Mat image(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(CV_32F, channels));
  const char* data = bytes.data() + offset;
  const std::size_t row_bytes = static_cast<std::size_t>(width) * channels * sizeof(float);
  for (int r = 0; r < image.rows; ++r) {  // PFM stores the bottom row first
    auto* dst = image.ptr<std::uint32_t>(image.rows - 1 - r);
    std::memcpy(dst, data + r * row_bytes, row_bytes);
    if (swap) {
      for (int i = 0; i < image.cols * channels; ++i) dst[i] = __builtin_bswap32(dst[i]);
    }
  }
  if (channels == 3) cv::cvtColor(image, image, cv::COLOR_RGB2BGR);
  return image;
}

cv::Mat read_pfm(const fs::path& path) { return parse_pfm(read_file(path), path.string()); }

std::string encode_pfm(const cv::Mat& image) {
  check_argument(image.depth() == CV_32F && (image.channels() == 1 || image.channels() == 3),
                 "encode_pfm: expected CV_32FC1 or CV_32FC3, got type ", image.type());
  static_assert(std::endian::native == std::endian::little,
                "PFM writer assumes a little-endian host");
  cv::Mat rgb;  // a new buffer: converting into a shallow copy would modify the caller's image
  if (image.channels() == 3) {
    cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  } else {
    rgb = image;
  }
  std::string out = (image.channels() == 3 ? "PF\n" : "Pf\n") + std::to_string(image.cols) + " " +
                    std::to_string(image.rows) + "\n-1\n";
  const std::size_t row_bytes =
      static_cast<std::size_t>(image.cols) * image.channels() * sizeof(float);
  for (int r = image.rows - 1; r >= 0; --r) out.append(rgb.ptr<char>(r), row_bytes);
  return out;
}

void write_pfm(const fs::path& path, const cv::Mat& image) {
  write_file_atomic(path, encode_pfm(image));
}

namespace {
void finite_range(const cv::Mat& values, double* lo, double* hi) {
  double min_value = std::numeric_limits<double>::infinity();
  double max_value = -min_value;
  for (int r = 0; r < values.rows; ++r) {
    const float* row = values.ptr<float>(r);
    for (int c = 0; c < values.cols; ++c) {
      if (std::isfinite(row[c])) {
        min_value = std::min<double>(min_value, row[c]);
        max_value = std::max<double>(max_value, row[c]);
      }
    }
  }
  if (!std::isfinite(min_value)) min_value = max_value = 0.0;
  if (max_value <= min_value) max_value = min_value + 1.0;
  *lo = min_value;
  *hi = max_value;
}
}  // namespace

cv::Mat colorize(const cv::Mat& values, double lo, double hi) {
  check_argument(!values.empty() && values.channels() == 1, "colorize: expected a one-channel map");
  cv::Mat floats;
  values.convertTo(floats, CV_32F);
  if (!(lo < hi)) finite_range(floats, &lo, &hi);
  cv::Mat gray(floats.size(), CV_8U);
  cv::Mat invalid(floats.size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < floats.rows; ++r) {
    const float* in = floats.ptr<float>(r);
    auto* out = gray.ptr<uchar>(r);
    for (int c = 0; c < floats.cols; ++c) {
      if (!std::isfinite(in[c])) {
        out[c] = 0;
        invalid.at<uchar>(r, c) = 255;
        continue;
      }
      out[c] = cv::saturate_cast<uchar>(255.0 * (in[c] - lo) / (hi - lo));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(gray, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), invalid);
  return colour;
}

cv::Mat colorize_with_legend(const cv::Mat& values, const std::string& label, double lo,
                             double hi) {
  cv::Mat floats;
  values.convertTo(floats, CV_32F);
  if (!(lo < hi)) finite_range(floats, &lo, &hi);
  const cv::Mat map = colorize(floats, lo, hi);
  const int bar_width = 18;
  const int margin = 70;
  const int height = std::max(map.rows, 120);
  cv::Mat canvas(height + 24, map.cols + bar_width + margin, CV_8UC3, cv::Scalar(255, 255, 255));
  map.copyTo(canvas(cv::Rect(0, 0, map.cols, map.rows)));
  cv::Mat ramp(height, 1, CV_32F);
  for (int r = 0; r < height; ++r)
    ramp.at<float>(r) = static_cast<float>(hi - (hi - lo) * r / (height - 1));
  cv::Mat bar;
  cv::resize(colorize(ramp, lo, hi), bar, cv::Size(bar_width, height), 0, 0, cv::INTER_NEAREST);
  bar.copyTo(canvas(cv::Rect(map.cols + 6, 0, bar_width, height)));
  const auto put = [&](const std::string& text, int y) {
    cv::putText(canvas, text, cv::Point(map.cols + bar_width + 10, y), cv::FONT_HERSHEY_SIMPLEX,
                0.35, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", hi);
  put(buffer, 10);
  std::snprintf(buffer, sizeof buffer, "%.4g", 0.5 * (lo + hi));
  put(buffer, height / 2 + 4);
  std::snprintf(buffer, sizeof buffer, "%.4g", lo);
  put(buffer, height - 2);
  cv::putText(canvas, label, cv::Point(2, height + 17), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return canvas;
}

}  // namespace onlinesurg::io

#include <cstdint>
#include <optional>
#include <string_view>

#include "onlinesurg/io/image.hpp"

namespace onlinesurg::io {
namespace {

std::uint32_t big32(std::string_view b, std::size_t at) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) << 24 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 8 |
         static_cast<unsigned char>(b[at + 3]);
}
std::uint32_t big16(std::string_view b, std::size_t at) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) << 8 |
         static_cast<unsigned char>(b[at + 1]);
}
std::uint32_t little32(std::string_view b, std::size_t at) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3])) << 24 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8 |
         static_cast<unsigned char>(b[at]);
}
std::uint32_t little16(std::string_view b, std::size_t at) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8 |
         static_cast<unsigned char>(b[at]);
}

/// JPEG: the first start-of-frame marker (SOF0..SOF15 except DHT, JPG, DAC) holds the size.
std::optional<ImageHeaderSize> jpeg_size(std::string_view b) {
  std::size_t at = 2;
  while (at + 9 <= b.size()) {
    if (static_cast<unsigned char>(b[at]) != 0xFF) return std::nullopt;
    const auto marker = static_cast<unsigned char>(b[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC)
      return ImageHeaderSize{big16(b, at + 7), big16(b, at + 5)};
    at += 2 + big16(b, at + 2);
  }
  return std::nullopt;
}

/// PNM (P1..P6): magic, then width and height as decimal text with `#` comments between.
std::optional<ImageHeaderSize> pnm_size(std::string_view b) {
  std::uint64_t values[2] = {0, 0};
  std::size_t at = 2;
  for (std::uint64_t& value : values) {
    while (at < b.size() &&
           (b[at] == '#' || b[at] == ' ' || b[at] == '\t' || b[at] == '\r' || b[at] == '\n')) {
      if (b[at] == '#') {
        while (at < b.size() && b[at] != '\n') ++at;
      } else {
        ++at;
      }
    }
    if (at >= b.size() || b[at] < '0' || b[at] > '9') return std::nullopt;
    while (at < b.size() && b[at] >= '0' && b[at] <= '9' && value < (std::uint64_t{1} << 40))
      value = value * 10 + static_cast<std::uint64_t>(b[at++] - '0');
  }
  return ImageHeaderSize{values[0], values[1]};
}

/// TIFF: tags 256 (width) and 257 (height) of the first image file directory.
std::optional<ImageHeaderSize> tiff_size(std::string_view b) {
  const bool little = b[0] == 'I';
  const auto u16 = [&](std::size_t at) { return little ? little16(b, at) : big16(b, at); };
  const auto u32 = [&](std::size_t at) { return little ? little32(b, at) : big32(b, at); };
  const std::uint64_t ifd = u32(4);
  if (ifd + 2 > b.size()) return std::nullopt;
  const std::uint32_t entries = u16(ifd);
  ImageHeaderSize size{0, 0};
  for (std::uint32_t e = 0; e < entries; ++e) {
    const std::uint64_t at = ifd + 2 + 12 * std::uint64_t{e};
    if (at + 12 > b.size()) break;
    const std::uint32_t tag = u16(at);
    const std::uint32_t type = u16(at + 2);
    const std::uint64_t value = type == 3 ? u16(at + 8) : u32(at + 8);  // SHORT or LONG
    if (tag == 256) size.width = value;
    if (tag == 257) size.height = value;
  }
  if (size.width == 0 || size.height == 0) return std::nullopt;
  return size;
}

}  // namespace

std::optional<ImageHeaderSize> peek_image_size(std::string_view b) {
  if (b.size() >= 24 && b.substr(0, 8) == "\x89PNG\r\n\x1a\n" && b.substr(12, 4) == "IHDR")
    return ImageHeaderSize{big32(b, 16), big32(b, 20)};
  if (b.size() >= 4 && static_cast<unsigned char>(b[0]) == 0xFF &&
      static_cast<unsigned char>(b[1]) == 0xD8)
    return jpeg_size(b);
  if (b.size() >= 26 && b.substr(0, 2) == "BM") {
    const auto height = static_cast<std::int32_t>(little32(b, 22));  // negative: top-down
    return ImageHeaderSize{little32(b, 18),
                           static_cast<std::uint64_t>(height < 0 ? -std::int64_t{height} : height)};
  }
  if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return pnm_size(b);
  if (b.size() >= 8 && (b.substr(0, 4) == std::string_view("II*\0", 4) ||
                        b.substr(0, 4) == std::string_view("MM\0*", 4)))
    return tiff_size(b);
  return std::nullopt;
}

}  // namespace onlinesurg::io

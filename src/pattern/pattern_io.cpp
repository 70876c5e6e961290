#include "onlinesurg/pattern/pattern_io.hpp"

#include <cstdio>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/pattern/codeword.hpp"

namespace onlinesurg::pattern {
namespace fs = std::filesystem;

fs::path sidecar_path(const fs::path& png) {
  fs::path sidecar = png;
  sidecar.replace_extension(".json");
  return sidecar;
}

std::string cells_checksum(const cv::Mat& cells) {
  std::uint64_t hash = 14695981039346656037ULL;
  for (int y = 0; y < cells.rows; ++y) {
    const auto* row = cells.ptr<std::uint8_t>(y);
    for (int x = 0; x < cells.cols; ++x) {
      hash ^= row[x] != 0 ? 1U : 0U;
      hash *= 1099511628211ULL;
    }
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

void check_binary_cells(const cv::Mat& cells, const std::string& what) {
  check_argument(!cells.empty(), what, ": empty image");
  check_argument(cells.type() == CV_8UC1, what, ": expected a one-channel 8-bit image (CV_8UC1)");
  for (int y = 0; y < cells.rows; ++y) {
    const auto* row = cells.ptr<std::uint8_t>(y);
    for (int x = 0; x < cells.cols; ++x) {
      check_argument(row[x] == 0 || row[x] == 255, what, ": not binary, cell (", x, ", ", y,
                     ") has value ", static_cast<int>(row[x]), " (expected 0 or 255)");
    }
  }
}

std::string pattern_info_json(const Pattern& pattern) {
  const PatternInfo& i = pattern.info;
  const io::Json json = {{"width", i.width},
                         {"height", i.height},
                         {"word_size", i.word_size},
                         {"min_distance", i.min_distance},
                         {"achieved_min_distance", i.achieved_min_distance},
                         {"seed", i.seed},
                         {"generator", i.generator},
                         {"windows", (i.width - i.word_size + 1) * (i.height - i.word_size + 1)},
                         {"checksum_fnv1a64", cells_checksum(pattern.cells)}};
  return json.dump(2) + "\n";
}

void write_pattern(const fs::path& png, const Pattern& pattern) {
  check_binary_cells(pattern.cells, "write_pattern");
  const PatternInfo& i = pattern.info;
  check_argument(i.width == pattern.cells.cols && i.height == pattern.cells.rows,
                 "write_pattern: info says ", i.width, "x", i.height, " but the image is ",
                 pattern.cells.cols, "x", pattern.cells.rows);
  check_word_size(i.word_size, "write_pattern: word_size");
  check_argument(i.word_size <= i.width && i.word_size <= i.height,
                 "write_pattern: word size larger than the pattern");
  check_argument(png.extension() == ".png",
                 "write_pattern: the pattern file must end in .png, got '", png.string(), "'");
  io::write_image(png, pattern.cells);
  io::write_file_atomic(sidecar_path(png), pattern_info_json(pattern));
}

cv::Mat read_pattern_cells(const fs::path& png) {
  cv::Mat image = io::read_image(png, io::ImageMode::kUnchanged);
  if (image.channels() != 1) throw InputError(png.string(), "pattern must be a one-channel image");
  if (image.depth() != CV_8U) throw InputError(png.string(), "pattern must be an 8-bit image");
  try {
    check_binary_cells(image, "pattern");
  } catch (const InvalidArgument& e) {
    throw InputError(png.string(), e.what());
  }
  return image;
}

Pattern read_pattern(const fs::path& png) {
  Pattern pattern;
  pattern.cells = read_pattern_cells(png);
  const fs::path sidecar = sidecar_path(png);
  const std::string source = sidecar.string();
  const io::Json json = io::read_json(sidecar);
  PatternInfo& i = pattern.info;
  i.width = io::json_get<int>(json, "width", source);
  i.height = io::json_get<int>(json, "height", source);
  i.word_size = io::json_get<int>(json, "word_size", source);
  i.min_distance = io::json_get<int>(json, "min_distance", source);
  i.achieved_min_distance = io::json_get_or<int>(json, "achieved_min_distance", -1, source);
  i.seed = io::json_get<std::uint64_t>(json, "seed", source);
  i.generator = io::json_get<std::string>(json, "generator", source);
  if (i.width != pattern.cells.cols || i.height != pattern.cells.rows) {
    throw InputError(source,
                     detail::concat("sidecar says ", i.width, "x", i.height, " but '", png.string(),
                                    "' is ", pattern.cells.cols, "x", pattern.cells.rows));
  }
  if (i.word_size < 1 || i.word_size > kMaxWordSize || i.word_size > i.width ||
      i.word_size > i.height) {
    throw InputError(source, detail::concat("word_size ", i.word_size, " is outside [1, ",
                                            kMaxWordSize, "] or larger than the pattern"));
  }
  if (i.min_distance < 1 || i.min_distance > i.word_size * i.word_size) {
    throw InputError(source,
                     detail::concat("min_distance ", i.min_distance, " is outside [1, n²]"));
  }
  const std::string checksum = io::json_get_or<std::string>(json, "checksum_fnv1a64", "", source);
  if (!checksum.empty() && checksum != cells_checksum(pattern.cells)) {
    throw InputError(source, "checksum does not match the cells of '" + png.string() +
                                 "' (image and sidecar belong to different patterns)");
  }
  return pattern;
}

}  // namespace onlinesurg::pattern

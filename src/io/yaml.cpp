#include "onlinesurg/io/yaml.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"
#include "storage_tree.hpp"

namespace onlinesurg::io {

namespace {

/// A cheap pass over an XML FileStorage text before OpenCV parses it: OpenCV's parser recurses
/// once per nesting level (a 40,000-deep document overflows the stack) and reads integers with
/// strtol into an int (99999999999999 becomes 276447231), so both are refused here. YAML and
/// JSON never reach OpenCV's parsers as written (storage_tree.hpp refuses the same itself).
class XmlScan {
 public:
  XmlScan(std::string_view text, std::string source)
      : text_(text), source_(std::move(source)), max_depth_(input_limits().max_nesting_depth) {}

  /// XML: open tags minus close tags; integers in text content.
  void scan_xml() {
    check_xml_header();
    int depth = 0;
    for (std::size_t i = 0; i < text_.size(); ++i) {
      if (text_[i] != '<') {
        if (!std::isspace(static_cast<unsigned char>(text_[i])) &&
            (i == 0 || std::isspace(static_cast<unsigned char>(text_[i - 1])) ||
             text_[i - 1] == '>')) {
          check_integer(token_at_text(i, " \t\r\n<"));
        }
        continue;
      }
      const bool special = i + 1 < text_.size() && (text_[i + 1] == '?' || text_[i + 1] == '!');
      const bool closing = i + 1 < text_.size() && text_[i + 1] == '/';
      const std::size_t end = text_.find(special && text_.substr(i, 4) == "<!--" ? "-->" : ">", i);
      if (end == std::string_view::npos) return;  // OpenCV reports the malformed tag
      if (!special) {
        depth += closing ? -1 : (text_[end - 1] == '/' ? 0 : 1);
        check_depth(depth);
      }
      i = end;
    }
  }

 private:
  std::string_view token_at_text(std::size_t i, const char* stops) const {
    const std::size_t end = text_.find_first_of(stops, i);
    return text_.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i);
  }
  /// OpenCV writes and reads `<?xml version="1.0"?>` then the root `<opencv_storage>`; its parser
  /// crashed (SEGV) on a malformed declaration such as "<?xml on=" (fuzzer finding), so nothing
  /// else is passed to it.
  void check_xml_header() const {
    std::string_view t = text_;
    const auto skip_space = [&t] {
      while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
    };
    const auto take = [&t](std::string_view word) {
      if (t.substr(0, word.size()) != word) return false;
      t.remove_prefix(word.size());
      return true;
    };
    skip_space();
    bool ok = take("<?xml version=\"1.0\"");
    skip_space();
    if (ok && take("encoding=\"")) {
      const std::size_t end = t.find('"');
      ok = end != std::string_view::npos && end > 0 &&
           t.substr(0, end).find_first_not_of(
               "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-") ==
               std::string_view::npos;
      if (ok) t.remove_prefix(end + 1);
      skip_space();
    }
    ok = ok && take("?>");
    skip_space();
    ok = ok && take("<opencv_storage>");
    if (ok) return;
    throw InputError(source_,
                     "not an OpenCV XML document: it must begin with "
                     "<?xml version=\"1.0\"?> and the root <opencv_storage>");
  }
  void check_depth(int depth) const {
    if (depth <= max_depth_) return;
    throw InputError(
        source_, detail::concat("nesting deeper than the limit max_nesting_depth = ", max_depth_));
  }
  /// A decimal or hexadecimal integer literal (what OpenCV reads as int) must fit an int.
  void check_integer(std::string_view token) const {
    std::string_view digits = token;
    if (!digits.empty() && (digits.front() == '-' || digits.front() == '+'))
      digits.remove_prefix(1);
    int base = 10;
    if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X')) {
      digits.remove_prefix(2);
      base = 16;
    }
    if (digits.empty()) return;
    for (const char c : digits) {
      if (base == 10 ? !std::isdigit(static_cast<unsigned char>(c))
                     : !std::isxdigit(static_cast<unsigned char>(c)))
        return;  // not an integer literal (a real, a string)
    }
    const std::string literal(token);
    errno = 0;
    const long long value = std::strtoll(literal.c_str(), nullptr, base);
    if (errno != ERANGE && value >= std::numeric_limits<int>::min() &&
        value <= std::numeric_limits<int>::max())
      return;
    throw InputError(source_, detail::concat("integer ", literal, " is outside the range of int"));
  }

  std::string_view text_;
  std::string source_;
  int max_depth_;
};

/// OpenCV keeps both entries of a key given twice in one mapping and returns the first; a
/// duplicate hides a typo or an edit conflict, so it is refused. Depth is bounded by the parsers.
void check_duplicate_keys(const cv::FileNode& node, const std::string& source) {
  if (node.isMap()) {
    std::vector<std::string> keys = node.keys();
    std::sort(keys.begin(), keys.end());
    const auto twice = std::adjacent_find(keys.begin(), keys.end());
    if (twice != keys.end()) throw InputError(source, "duplicate key '" + *twice + "'");
  }
  if (!node.isMap() && !node.isSeq()) return;
  for (const cv::FileNode& child : node) {
    if (child.isMap() || child.isSeq()) check_duplicate_keys(child, source);
  }
}

/// An opencv-matrix map must state integer rows and cols whose product the data holds, checked
/// before OpenCV allocates rows × cols (`cols: z` or `rows: 100000` with 9 values allocated GBs).
void check_matrix_claim(const cv::FileNode& node, const std::string& key,
                        const std::string& source) {
  if (!node.isMap()) return;
  const cv::FileNode rows = node["rows"];
  const cv::FileNode cols = node["cols"];
  const cv::FileNode data = node["data"];
  if (!rows.isInt() || !cols.isInt() || !data.isSeq()) {
    throw InputError(source, "key '" + key +
                                 "' is not an opencv-matrix with integer rows, cols "
                                 "and a data sequence");
  }
  const int r = static_cast<int>(rows);
  const int c = static_cast<int>(cols);
  if (r < 0 || c < 0 ||
      static_cast<std::uint64_t>(r) * static_cast<std::uint64_t>(c) > data.size()) {
    throw InputError(source, detail::concat("key '", key, "' claims ", r, "x", c, " but holds ",
                                            data.size(), " values"));
  }
}

}  // namespace

cv::FileStorage parse_storage(const std::string& text, StorageFormat format,
                              const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(source, "file is empty, expected an OpenCV FileStorage document");
  // OpenCV's parsers treat the buffer as a C string; a NUL byte inside crashed the XML parser
  // (fuzzer finding). A text format never holds one.
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw InputError(source,
                     detail::concat("holds a NUL byte at offset ", nul, ", not a text file"));
  if (format == StorageFormat::kXml) XmlScan(text, source).scan_xml();
  const char* name = format == StorageFormat::kJson  ? "JSON"
                     : format == StorageFormat::kXml ? "XML"
                                                     : "YAML";
  cv::FileStorage storage;
  try {
    if (format == StorageFormat::kXml) {
      storage.open(text,
                   cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_XML);
    } else {
      // YAML and JSON are read by the project's strict parsers; OpenCV parses only what its own
      // emitter wrote of the result (its YAML parser hangs on malformed text: issue 14).
      const detail::StorageNode tree = format == StorageFormat::kJson
                                           ? detail::json_to_tree(parse_json(text, source), source)
                                           : detail::parse_yaml_tree(text, source);
      if (tree.kind != detail::StorageNode::Kind::kMap)
        throw InputError(source,
                         detail::concat("the ", name, " document is not a mapping of keys"));
      storage.open(detail::emit_with_opencv(tree),
                   cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    }
  } catch (const InputError&) {
    throw;  // the strict parsers' own messages name the line already
  } catch (const cv::Exception& e) {
    throw InputError(source, detail::concat("malformed ", name, ": ", e.err));
  } catch (const std::exception& e) {  // e.g. length_error: OpenCV sizing a string from garbage
    throw InputError(source, detail::concat("malformed ", name, " (", e.what(), ")"));
  }
  if (!storage.isOpened())
    throw InputError(source, detail::concat("cannot parse as OpenCV ", name));
  if (!storage.root().isMap())  // every reader looks its keys up in a top-level mapping
    throw InputError(source, detail::concat("the ", name, " document is not a mapping of keys"));
  check_duplicate_keys(storage.root(), source);
  return storage;
}

cv::FileStorage open_storage(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  const StorageFormat format = ext == ".json"  ? StorageFormat::kJson
                               : ext == ".xml" ? StorageFormat::kXml
                                               : StorageFormat::kYaml;
  return parse_storage(read_file(path), format, path.string());
}

cv::Mat read_matrix(const cv::FileStorage& storage, const std::string& key, int rows, int cols,
                    const std::string& source) {
  return read_matrix(storage[key], key, rows, cols, source);
}

cv::Mat read_matrix(const cv::FileNode& node, const std::string& key, int rows, int cols,
                    const std::string& source) {
  if (node.empty() || node.isNone()) throw InputError(source, "missing key '" + key + "'");
  check_matrix_claim(node, key, source);
  cv::Mat matrix;
  try {
    node >> matrix;
  } catch (const cv::Exception& e) {
    throw InputError(source, "key '" + key + "' is not a matrix: " + e.err);
  }
  if (matrix.empty()) throw InputError(source, "key '" + key + "' is not an opencv-matrix");
  if (matrix.channels() != 1) throw InputError(source, "key '" + key + "' must have one channel");
  if ((rows > 0 && matrix.rows != rows) || (cols > 0 && matrix.cols != cols)) {
    throw InputError(source, "key '" + key + "' is " + std::to_string(matrix.rows) + "x" +
                                 std::to_string(matrix.cols) + ", expected " +
                                 std::to_string(rows) + "x" + std::to_string(cols));
  }
  matrix.convertTo(matrix, CV_64F);
  for (int r = 0; r < matrix.rows; ++r) {
    for (int c = 0; c < matrix.cols; ++c) {
      if (!std::isfinite(matrix.at<double>(r, c))) {
        throw InputError(source, "key '" + key + "' holds a non-finite value at (" +
                                     std::to_string(r) + "," + std::to_string(c) + ")");
      }
    }
  }
  return matrix;
}

int read_int(const cv::FileStorage& storage, const std::string& key, const std::string& source) {
  const cv::FileNode node = storage[key];
  if (node.empty() || node.isNone()) throw InputError(source, "missing key '" + key + "'");
  if (!node.isInt()) throw InputError(source, "key '" + key + "' must be an integer");
  return static_cast<int>(node);
}

void write_storage(const std::filesystem::path& path,
                   const std::function<void(cv::FileStorage&)>& write) {
  cv::FileStorage storage(
      ".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  write(storage);
  write_file_atomic(path, storage.releaseAndGetString());
}

}  // namespace onlinesurg::io

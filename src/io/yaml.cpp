#include "onlinesurg/io/yaml.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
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

/// A cheap pass over a FileStorage text before OpenCV parses it: OpenCV's parsers recurse once
/// per nesting level (a 40,000-deep `[[[...]]]` overflows the stack) and read integers with
/// strtol into an int (99999999999999 becomes 276447231), so both are refused here.
class StorageScan {
 public:
  StorageScan(std::string_view text, std::string source)
      : text_(text), source_(std::move(source)), max_depth_(input_limits().max_nesting_depth) {}

  /// YAML (indentation, `- ` items and flow brackets) or JSON (brackets and braces).
  void scan_yaml_or_json(bool json) {
    std::vector<std::size_t> indents;  // block nesting of YAML, by indentation
    char quote = 0;
    while (next_line()) {
      std::size_t i = line_.find_first_not_of(' ');
      if (i == std::string_view::npos) continue;
      if (!json && quote == 0 && flow_ == 0 && line_[i] == '%' && seen_content_) {
        // Directives come before the document; OpenCV 4.6 hung on "----a\n----b\n% " (fuzzer).
        throw InputError(source_, detail::concat("a '%' directive after the content", where()));
      }
      if (!json && quote == 0 && flow_ == 0 && line_[i] == '%') {
        check_directive(line_.substr(i));
        continue;
      }
      if (!json && quote == 0 && flow_ == 0 && line_[i] != '#' && line_[i] != '%')
        check_block_line(i, indents);
      int items = 0;  // compact nested sequences: "- - - x"
      char previous = 0;
      for (; i < line_.size(); ++i) {
        const char c = line_[i];
        if (quote != 0) {
          if (c == '\\' && quote == '"')
            ++i;
          else if (c == quote)
            quote = 0;
          previous = 'q';
          continue;
        }
        if (c == ' ' || c == '\t' || c == '\r') continue;
        const bool value_start = previous == 0 || std::strchr(":[{,-?", previous) != nullptr;
        if (c == '#' && !json && (i == 0 || line_[i - 1] == ' ')) break;
        if ((c == '"' || c == '\'') && (json || value_start)) {
          quote = c;
        } else if (c == '[' || c == '{') {
          ++flow_;
        } else if (c == ']' || c == '}') {
          flow_ = std::max(0, flow_ - 1);
        } else if (c == '-' && !json && flow_ == 0 && value_start && i + 1 < line_.size() &&
                   line_[i + 1] == ' ') {
          ++items;
        } else if (value_start) {
          check_integer(token_at(i, " \t\r,]}#"));
        }
        check_depth(static_cast<int>(indents.size()) + items + flow_);
        previous = c;
      }
      if (json) quote = 0;  // JSON strings do not span lines
    }
    // A '[' or '{' never closed is malformed; OpenCV 4.6's parser hung on one such document
    // (fuzzer finding: " cv-icvta:v2 [cx\nx\n\xa0 ") instead of reporting it.
    if (!json && flow_ > 0)
      throw InputError(source_, "a '[' or '{' is never closed (at the end of the file)");
  }

  /// A block line of YAML (not a comment or directive) at indentation `i`: document markers,
  /// lines that only look like one, and the block nesting by indentation.
  void check_block_line(std::size_t i, std::vector<std::size_t>& indents) {
    const bool content_before = seen_content_;
    seen_content_ = true;  // a "---" marker ends the directives too
    const std::string_view rest = line_.substr(i);
    const bool marker =
        rest.substr(0, 3) == "---" && (rest.size() == 3 || rest[3] == ' ' || rest[3] == '\r');
    if (marker && content_before) {
      // One document a file: OpenCV 4.6's parser hung on a stream of several (fuzzer finding:
      // "---\n!: L:2.0\n;---\n#a\n---\n#--").
      throw InputError(source_, detail::concat("a second '---' document marker: one document "
                                               "a file",
                                               where()));
    }
    if (marker) {
      // OpenCV writes "---" alone; its parser hung on "---  tati%YAML:1.0" followed by an
      // open quote (fuzzer finding), so a document marker carries nothing but a comment.
      const std::size_t after = rest.find_first_not_of(" \r", 3);
      if (after != std::string_view::npos && rest[after] != '#')
        throw InputError(source_,
                         detail::concat("content after the '---' document marker", where()));
    } else {
      // Not a marker but starting like one ("-----  tati"): OpenCV 4.6's parser hung on such
      // a line followed by a quoted "---" (fuzzer finding); no calibration file has one.
      if (rest.substr(0, 2) == "--")
        throw InputError(source_, detail::concat("a line starting with '--' that is no '---' "
                                                 "document marker",
                                                 where()));
      check_base_indent(i);
      while (!indents.empty() && indents.back() > i) indents.pop_back();
      if (indents.empty() || indents.back() < i) indents.push_back(i);
    }
  }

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
  bool next_line() {
    if (pos_ > text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line_ = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_number_;
    return true;
  }
  std::string_view token_at(std::size_t i, const char* stops) const {
    const std::size_t end = line_.find_first_of(stops, i);
    return line_.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i);
  }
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
  /// The only directive OpenCV writes and reads is the YAML version; its parser hung on other
  /// '%' lines (fuzzer finding: "%ccc{\n   cccYAML:1.0\n---"), so they are refused.
  void check_directive(std::string_view directive) const {
    std::string_view rest = directive;
    while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\r')) rest.remove_suffix(1);
    const std::string_view minor = rest.size() > 8 ? rest.substr(8) : std::string_view();
    const bool version = (rest.substr(0, 8) == "%YAML:1." || rest.substr(0, 8) == "%YAML 1.") &&
                         !minor.empty() &&
                         minor.find_first_not_of("0123456789") == std::string_view::npos;
    if (version) return;
    throw InputError(source_,
                     detail::concat("unsupported directive (only %YAML:1.x is read)", where()));
  }
  /// A block line indented less than the first key is invalid YAML, and OpenCV 4.6's parser
  /// loops forever on some of them (fuzzer finding: "   a: 3\nD1: -6,\n    x").
  void check_base_indent(std::size_t indent) {
    if (!base_indent_) base_indent_ = indent;
    if (indent >= *base_indent_) return;
    throw InputError(source_, detail::concat("indented less than the first key", where()));
  }
  void check_depth(int depth) const {
    if (depth <= max_depth_) return;
    throw InputError(
        source_,
        detail::concat("nesting deeper than the limit max_nesting_depth = ", max_depth_, where()));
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
    throw InputError(source_,
                     detail::concat("integer ", literal, " is outside the range of int", where()));
  }
  [[nodiscard]] std::string where() const {
    return line_number_ > 0 ? detail::concat(" (line ", line_number_, ")") : std::string();
  }

  std::string_view text_;
  std::string source_;
  int max_depth_;
  std::size_t pos_ = 0;
  std::size_t line_number_ = 0;
  std::string_view line_;
  int flow_ = 0;
  std::optional<std::size_t> base_indent_;
  bool seen_content_ = false;
};

/// OpenCV keeps both entries of a key given twice in one mapping and returns the first; a
/// duplicate hides a typo or an edit conflict, so it is refused. Depth is bounded by the scan.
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
  StorageScan scan(text, source);
  if (format == StorageFormat::kXml)
    scan.scan_xml();
  else
    scan.scan_yaml_or_json(format == StorageFormat::kJson);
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

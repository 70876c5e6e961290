#include "storage_tree.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"

namespace onlinesurg::io::detail {

namespace {

/// OpenCV's parser refuses scalars longer than CV_FS_MAX_LEN (4096); stay below it.
constexpr std::size_t kMaxScalarLength = 4000;

bool is_key_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_'; }
bool is_key_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
}
bool is_digits(std::string_view s, bool hex) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [hex](char c) {
    return hex ? std::isxdigit(static_cast<unsigned char>(c)) != 0
               : std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
}
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// A real as OpenCV writes and people type it: digits with an optional point and exponent, or
/// YAML's .nan/.inf spellings.
bool is_real_literal(std::string_view s) {
  std::string_view body = s;
  if (!body.empty() && (body.front() == '+' || body.front() == '-')) body.remove_prefix(1);
  for (const char* special : {".nan", ".NaN", ".NAN", ".Nan", ".inf", ".Inf", ".INF"}) {
    if (body == special) return true;
  }
  const std::size_t e = body.find_first_of("eE");
  const std::string_view mantissa = body.substr(0, e);
  if (e != std::string_view::npos) {
    std::string_view exponent = body.substr(e + 1);
    if (!exponent.empty() && (exponent.front() == '+' || exponent.front() == '-'))
      exponent.remove_prefix(1);
    if (!is_digits(exponent, false)) return false;
  }
  const std::size_t point = mantissa.find('.');
  if (point == std::string_view::npos)
    return e != std::string_view::npos && is_digits(mantissa, false);
  const std::string_view whole = mantissa.substr(0, point);
  const std::string_view fraction = mantissa.substr(point + 1);
  return (whole.empty() || is_digits(whole, false)) &&
         (fraction.empty() || is_digits(fraction, false)) && !(whole.empty() && fraction.empty());
}

/// Reads one scalar's text into a node: int, real or string, each checked.
class ScalarReader {
 public:
  explicit ScalarReader(const std::string& source) : source_(source) {}

  [[nodiscard]] StorageNode plain(std::string_view token, std::size_t line) const {
    StorageNode node;
    std::string_view digits = token;
    if (!digits.empty() && (digits.front() == '-' || digits.front() == '+'))
      digits.remove_prefix(1);
    const bool hex =
        digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X');
    if (hex ? is_digits(digits.substr(2), true) : is_digits(digits, false)) {
      const std::string literal(token);
      if (!hex && digits.size() > 1 && digits[0] == '0')  // OpenCV reads "010" as octal 8
        fail(line, detail::concat("integer ", literal,
                                  " has a leading zero (octal to OpenCV, decimal to YAML 1.2)"));
      errno = 0;
      const long long value = std::strtoll(literal.c_str(), nullptr, hex ? 16 : 10);
      if (errno == ERANGE || value < std::numeric_limits<int>::min() ||
          value > std::numeric_limits<int>::max())
        fail(line, detail::concat("integer ", literal, " is outside the range of int"));
      node.kind = StorageNode::Kind::kInt;
      node.integer = static_cast<int>(value);
      return node;
    }
    if (is_real_literal(token)) {
      std::string literal(token);
      const std::size_t dot = literal.find('.');
      if (dot != std::string::npos && dot + 1 < literal.size() &&
          std::isalpha(static_cast<unsigned char>(literal[dot + 1])) != 0) {
        const bool nan = literal[dot + 1] == 'n' || literal[dot + 1] == 'N';
        node.real =
            nan ? std::numeric_limits<double>::quiet_NaN()
                : (literal.front() == '-' ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
      } else {
        node.real = std::strtod(literal.c_str(), nullptr);
        if (!std::isfinite(node.real))
          fail(line, detail::concat("number ", literal, " is outside the range of double"));
      }
      node.kind = StorageNode::Kind::kReal;
      return node;
    }
    return string(token, line);
  }

  /// A string value: ASCII printable only (OpenCV's emitter escapes other bytes by sign-extending
  /// them), bounded in length, without the quote and backslash characters its emitter and parser
  /// disagree on.
  [[nodiscard]] StorageNode string(std::string_view text, std::size_t line) const {
    if (text.size() > kMaxScalarLength)
      fail(line, detail::concat("a value longer than ", kMaxScalarLength, " characters"));
    for (const char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u > 0x7e)
        fail(line, "a string holds a character that is not printable ASCII");
      if (c == '"' || c == '\\')
        fail(line, "a string holds a '\"' or '\\', which FileStorage does not carry");
    }
    StorageNode node;
    node.kind = StorageNode::Kind::kString;
    node.text = std::string(text);
    return node;
  }

  [[noreturn]] void fail(std::size_t line, const std::string& reason) const {
    throw InputError(source_, line > 0 ? detail::concat(reason, " (line ", line, ")") : reason);
  }

 private:
  const std::string& source_;
};

/// Reads a quoted scalar starting at s[pos] (a '"' or '\''); pos ends after the closing quote.
std::string read_quoted(std::string_view s, std::size_t& pos, const ScalarReader& scalars,
                        std::size_t line) {
  const char quote = s[pos++];
  std::string out;
  while (pos < s.size()) {
    const char c = s[pos++];
    if (c == quote) {
      if (quote == '\'' && pos < s.size() && s[pos] == '\'') {  // '' is one quote
        out += '\'';
        ++pos;
        continue;
      }
      return out;
    }
    if (c == '\\' && quote == '"') {
      if (pos >= s.size()) break;
      const char e = s[pos++];
      const char* known = "nt\\\"/";
      if (std::strchr(known, e) == nullptr || e == '\0')
        scalars.fail(line, detail::concat("unsupported escape '\\", e, "' in a quoted string"));
      out += e == 'n' ? '\n' : e == 't' ? '\t' : e;
      continue;
    }
    out += c;
  }
  scalars.fail(line, "a quoted string is not closed");
}

/// Flow collections `[...]` and `{...}`, joined into one text beforehand.
class FlowParser {
 public:
  FlowParser(std::string_view text, std::size_t line, int depth, int max_depth,
             const ScalarReader& scalars)
      : s_(text), line_(line), base_depth_(depth), max_depth_(max_depth), scalars_(scalars) {}

  StorageNode parse() {
    StorageNode node = value(base_depth_);
    skip_blanks();
    if (pos_ != s_.size()) scalars_.fail(line_, "content after the closing bracket");
    return node;
  }

 private:
  StorageNode value(int depth) {
    if (depth > max_depth_)
      scalars_.fail(
          line_, detail::concat("nesting deeper than the limit max_nesting_depth = ", max_depth_));
    skip_blanks();
    if (pos_ >= s_.size()) scalars_.fail(line_, "a value is missing");
    const char c = s_[pos_];
    if (c == '[') return sequence(depth);
    if (c == '{') return mapping(depth);
    if (c == '"' || c == '\'')
      return scalars_.string(read_quoted(s_, pos_, scalars_, line_), line_);
    if (c == '!' && s_.substr(pos_, 2) == "!!") {
      const std::string tag = read_tag();
      skip_blanks();
      if (pos_ >= s_.size() || s_[pos_] != '{')
        scalars_.fail(line_, "a !!" + tag + " tag on something that is not a mapping");
      StorageNode node = mapping(depth);
      node.tag = tag;
      return node;
    }
    if (std::strchr("]},:&*!|>@`%?#", c) != nullptr)
      scalars_.fail(line_, detail::concat("unexpected '", c, "' where a value was expected"));
    const std::size_t end = s_.find_first_of(",[]{}", pos_);
    const std::string_view token = trim(s_.substr(pos_, end - pos_));
    pos_ = end == std::string_view::npos ? s_.size() : end;
    return scalars_.plain(token, line_);
  }

  StorageNode sequence(int depth) {
    StorageNode node;
    node.kind = StorageNode::Kind::kSeq;
    ++pos_;  // '['
    while (true) {
      skip_blanks();
      if (pos_ < s_.size() && s_[pos_] == ']') break;
      node.items.push_back(value(depth + 1));
      after_entry(']');
    }
    ++pos_;
    return node;
  }

  StorageNode mapping(int depth) {
    StorageNode node;
    ++pos_;  // '{'
    while (true) {
      skip_blanks();
      if (pos_ < s_.size() && s_[pos_] == '}') break;
      const std::size_t start = pos_;
      if (pos_ >= s_.size() || !is_key_start(s_[pos_]))
        scalars_.fail(line_, "expected a key in a flow mapping");
      while (pos_ < s_.size() && is_key_char(s_[pos_])) ++pos_;
      std::string key(s_.substr(start, pos_ - start));
      skip_blanks();
      if (pos_ >= s_.size() || s_[pos_] != ':')
        scalars_.fail(line_, "expected ':' after the key '" + key + "'");
      ++pos_;
      node.keys.push_back(std::move(key));
      node.values.push_back(value(depth + 1));
      after_entry('}');
    }
    ++pos_;
    return node;
  }

  /// After an entry: a ',' (consumed) or the closing bracket (left for the caller).
  void after_entry(char close) {
    skip_blanks();
    if (pos_ < s_.size() && s_[pos_] == ',') {
      ++pos_;
    } else if (pos_ >= s_.size() || s_[pos_] != close) {
      scalars_.fail(line_, detail::concat("expected ',' or '", close, "' in a flow collection"));
    }
  }

  std::string read_tag() {
    pos_ += 2;
    const std::size_t start = pos_;
    while (pos_ < s_.size() && (is_key_char(s_[pos_]))) ++pos_;
    const std::string tag(s_.substr(start, pos_ - start));
    if (tag != "opencv-matrix" && tag != "opencv-nd-matrix")
      scalars_.fail(line_, "unsupported tag '!!" + tag + "' (only !!opencv-matrix is read)");
    return tag;
  }

  void skip_blanks() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
  }

  std::string_view s_;
  std::size_t line_;
  int base_depth_;
  int max_depth_;
  const ScalarReader& scalars_;
  std::size_t pos_ = 0;
};

struct Line {
  std::size_t number = 0;  ///< 1-based, for errors
  std::size_t indent = 0;
  std::string content;  ///< without indentation, comment and trailing blanks
};

/// Whether characters lie inside a quoted scalar; a quote opens one only where a value starts
/// (after ':', '[', '{', ',', '-', '?' or at the start), so "operator's" stays plain.
class QuoteScanner {
 public:
  /// Feeds the next character; true when it lies outside quotes (quote characters are inside).
  bool feed(char c) {
    if (escaped_) {
      escaped_ = false;
      return false;
    }
    if (quote_ != 0) {
      if (c == '\\' && quote_ == '"') {
        escaped_ = true;
      } else if (c == quote_) {
        quote_ = 0;
      }
      return false;
    }
    if ((c == '"' || c == '\'') &&
        (previous_ == 0 || std::strchr(":[{,-?", previous_) != nullptr)) {
      quote_ = c;
      return false;
    }
    if (c != ' ' && c != '\t') previous_ = c;
    return true;
  }
  [[nodiscard]] bool open() const { return quote_ != 0; }

 private:
  char quote_ = 0;
  char previous_ = 0;  // last character outside quotes that is no blank
  bool escaped_ = false;
};

/// Where a comment starts in a line: a '#' at its start or after a blank, outside quotes.
std::size_t comment_start(std::string_view line) {
  QuoteScanner quotes;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (quotes.feed(line[i]) && line[i] == '#' &&
        (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t'))
      return i;
  }
  return std::string_view::npos;
}

/// The block structure of YAML by indentation, flow collections handed to FlowParser.
class BlockParser {
 public:
  BlockParser(std::string_view text, const std::string& source)
      : scalars_(source), max_depth_(input_limits().max_nesting_depth) {
    split_lines(text);
  }

  StorageNode parse() {
    if (lines_.empty())
      scalars_.fail(0, "the YAML document is not a mapping of keys (it is empty)");
    const std::size_t base = lines_.front().indent;
    if (is_item(lines_.front().content))
      scalars_.fail(lines_.front().number, "the YAML document is not a mapping of keys");
    StorageNode root = mapping(base, 1);
    if (current_ < lines_.size())
      scalars_.fail(lines_[current_].number, "indented less than the first key");
    return root;
  }

 private:
  void split_lines(std::string_view text) {
    bool in_header = true;  // directives and the "---" marker come first
    bool ended = false;     // after a "..." document end
    std::size_t number = 0;
    for (std::size_t pos = 0; pos <= text.size();) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      std::string_view raw = text.substr(pos, end - pos);
      pos = end + 1;
      ++number;
      if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
      for (const char c : raw) {
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t')
          scalars_.fail(number, "a control character");
      }
      const std::string_view body = trim(raw.substr(0, comment_start(raw)));
      if (body.empty()) continue;
      const std::size_t indent = raw.find_first_not_of(' ');
      if (raw[indent] == '\t') scalars_.fail(number, "a tab in the indentation");
      if (ended) scalars_.fail(number, "content after the '...' document end");
      if (body.front() == '%') {
        if (!in_header) scalars_.fail(number, "a '%' directive after the content");
        check_directive(body, number);
        continue;
      }
      if (body.substr(0, 3) == "---" && (body.size() == 3 || body[3] == ' ')) {
        if (!in_header)
          scalars_.fail(number, "a second '---' document marker: one document a file");
        if (body.size() > 3) scalars_.fail(number, "content after the '---' document marker");
        in_header = false;
        continue;
      }
      if (body == "...") {
        ended = true;
        continue;
      }
      in_header = false;
      lines_.push_back({number, indent, std::string(body)});
    }
  }

  /// The only directive OpenCV writes is the YAML version, "%YAML:1.0" (the spec's "%YAML 1.2"
  /// too); anything else (%TAG, other versions) would change what the rest of the file means.
  void check_directive(std::string_view body, std::size_t number) const {
    const std::string_view head = body.substr(0, 8);
    const std::string_view minor = body.size() > 8 ? body.substr(8) : std::string_view();
    const bool version = (head == "%YAML:1." || head == "%YAML 1.") && !minor.empty() &&
                         minor.find_first_not_of("0123456789") == std::string_view::npos;
    if (!version) scalars_.fail(number, "unsupported directive (only %YAML:1.x is read)");
  }
  static bool is_item(std::string_view s) { return s[0] == '-' && (s.size() == 1 || s[1] == ' '); }
  /// Length of a leading `key:` (followed by a blank or the end), 0 when there is none.
  static std::size_t key_length(std::string_view s) {
    if (s.empty() || !is_key_start(s[0])) return 0;
    std::size_t i = 1;
    while (i < s.size() && is_key_char(s[i])) ++i;
    if (i < s.size() && s[i] == ':' && (i + 1 == s.size() || s[i + 1] == ' ' || s[i + 1] == '\t'))
      return i;
    return 0;
  }

  void check_depth(int depth, std::size_t line) const {
    if (depth > max_depth_)
      scalars_.fail(
          line, detail::concat("nesting deeper than the limit max_nesting_depth = ", max_depth_));
  }
  bool at(std::size_t indent) const {
    return current_ < lines_.size() && lines_[current_].indent == indent;
  }
  void expect_no_deeper(std::size_t indent) const {
    if (current_ < lines_.size() && lines_[current_].indent > indent)
      scalars_.fail(lines_[current_].number, "unexpected indentation");
  }

  StorageNode block(std::size_t indent, int depth) {
    check_depth(depth, lines_[current_].number);
    return is_item(lines_[current_].content) ? sequence(indent, depth) : mapping(indent, depth);
  }

  StorageNode sequence(std::size_t indent, int depth) {
    StorageNode node;
    node.kind = StorageNode::Kind::kSeq;
    while (at(indent) && is_item(lines_[current_].content)) {
      Line& line = lines_[current_];
      const std::size_t skip =
          std::min(line.content.find_first_not_of(' ', 1), line.content.size());
      if (skip == line.content.size()) {  // "-" alone: the item is the block below
        ++current_;
        if (current_ >= lines_.size() || lines_[current_].indent <= indent)
          scalars_.fail(line.number, "an empty sequence item");
        node.items.push_back(block(lines_[current_].indent, depth + 1));
        continue;
      }
      std::string rest = line.content.substr(skip);
      if (is_item(rest) || key_length(rest) > 0) {  // compact "- key: v" or "- - v"
        line.indent = indent + skip;
        line.content = std::move(rest);
        node.items.push_back(block(line.indent, depth + 1));
      } else {
        node.items.push_back(inline_value(rest, line.number, depth + 1));
      }
    }
    expect_no_deeper(indent);
    return node;
  }

  StorageNode mapping(std::size_t indent, int depth) {
    StorageNode node;
    while (at(indent)) {
      const Line& line = lines_[current_];
      const std::size_t number = line.number;
      if (is_item(line.content)) scalars_.fail(number, "a sequence item where a key was expected");
      const std::size_t length = key_length(line.content);
      if (length == 0)
        scalars_.fail(number,
                      "expected 'key: value' (a key is a letter or '_', then letters, digits, "
                      "'_' or '-')");
      std::string key = line.content.substr(0, length);
      std::string rest(trim(std::string_view(line.content).substr(length + 1)));
      std::string tag;
      if (rest.rfind("!!", 0) == 0) {
        const std::size_t end = std::min(rest.find(' '), rest.size());
        tag = rest.substr(2, end - 2);
        if (tag != "opencv-matrix" && tag != "opencv-nd-matrix")
          scalars_.fail(number, "unsupported tag '!!" + tag + "' (only !!opencv-matrix is read)");
        rest = std::string(trim(std::string_view(rest).substr(end)));
      }
      StorageNode value;
      if (rest.empty()) {
        ++current_;
        if (current_ < lines_.size() && lines_[current_].indent > indent) {
          value = block(lines_[current_].indent, depth + 1);
        } else if (at(indent) && is_item(lines_[current_].content)) {
          value = sequence(indent, depth + 1);  // "key:" then "- item" at the key's indentation
        } else {
          scalars_.fail(number, "key '" + key + "' has no value");
        }
      } else {
        value = inline_value(rest, number, depth + 1);
      }
      if (!tag.empty()) {
        if (value.kind != StorageNode::Kind::kMap)
          scalars_.fail(number, "a !!" + tag + " tag on something that is not a mapping");
        value.tag = tag;
      }
      node.keys.push_back(std::move(key));
      node.values.push_back(std::move(value));
    }
    expect_no_deeper(indent);
    return node;
  }

  /// A value on the line of its key or item: a flow collection (possibly over several lines)
  /// or a scalar. Consumes the lines it reads.
  StorageNode inline_value(const std::string& rest, std::size_t number, int depth) {
    check_depth(depth, number);
    if (rest[0] == '[' || rest[0] == '{') {
      const std::string flow = gather_flow(rest, number);
      return FlowParser(flow, number, depth, max_depth_, scalars_).parse();
    }
    ++current_;
    if (rest[0] == '"' || rest[0] == '\'') {
      std::size_t pos = 0;
      const std::string text = read_quoted(rest, pos, scalars_, number);
      if (!trim(std::string_view(rest).substr(pos)).empty())
        scalars_.fail(number, "content after a quoted string");
      return scalars_.string(text, number);
    }
    if (std::strchr("]},&*!|>@`%?", rest[0]) != nullptr)
      scalars_.fail(number, detail::concat("unsupported YAML: a value starting with '", rest[0],
                                           "' (anchors, aliases, tags, block scalars)"));
    if (rest.find(": ") != std::string::npos || rest.back() == ':')
      scalars_.fail(number, "a ': ' inside a value (quote the value)");
    return scalars_.plain(rest, number);
  }

  /// Joins the lines of one flow collection, from `first` (the rest of the current line) to its
  /// closing bracket; quotes do not span lines.
  std::string gather_flow(const std::string& first, std::size_t number) {
    std::string flow;
    int open = 0;
    QuoteScanner quotes;
    std::string_view piece = first;
    while (true) {
      for (std::size_t i = 0; i < piece.size(); ++i) {
        const char c = piece[i];
        if (!quotes.feed(c)) continue;
        if (c == '[' || c == '{') ++open;
        if (c == ']' || c == '}') --open;
        if (open == 0) {
          flow += piece.substr(0, i + 1);
          if (!trim(piece.substr(i + 1)).empty())
            scalars_.fail(lines_[current_].number, "content after the closing bracket");
          ++current_;
          return flow;
        }
      }
      if (quotes.open()) scalars_.fail(lines_[current_].number, "a quoted string is not closed");
      flow += piece;
      flow += ' ';
      ++current_;
      if (current_ >= lines_.size())
        scalars_.fail(number, "a '[' or '{' is never closed (at the end of the file)");
      piece = lines_[current_].content;
    }
  }

  ScalarReader scalars_;
  int max_depth_;
  std::vector<Line> lines_;
  std::size_t current_ = 0;
};

/// Refuses a key given twice in one mapping, anywhere in the tree (OpenCV keeps both and returns
/// the first: a duplicate hides a typo or an edit conflict). Depth is bounded by the parser.
void check_unique_keys(const StorageNode& node, const std::string& source) {
  if (node.kind == StorageNode::Kind::kMap) {
    std::vector<std::string_view> keys(node.keys.begin(), node.keys.end());
    std::sort(keys.begin(), keys.end());
    const auto twice = std::adjacent_find(keys.begin(), keys.end());
    if (twice != keys.end())
      throw InputError(source, "duplicate key '" + std::string(*twice) + "'");
    for (const StorageNode& value : node.values) check_unique_keys(value, source);
  } else if (node.kind == StorageNode::Kind::kSeq) {
    for (const StorageNode& item : node.items) check_unique_keys(item, source);
  }
}

void emit(cv::FileStorage& fs, const std::string& key, const StorageNode& node) {
  switch (node.kind) {
    case StorageNode::Kind::kMap:
      fs.startWriteStruct(key, cv::FileNode::MAP, node.tag);
      for (std::size_t i = 0; i < node.keys.size(); ++i) emit(fs, node.keys[i], node.values[i]);
      fs.endWriteStruct();
      break;
    case StorageNode::Kind::kSeq: {
      const bool scalars = std::all_of(node.items.begin(), node.items.end(), [](const auto& item) {
        return item.kind != StorageNode::Kind::kMap && item.kind != StorageNode::Kind::kSeq;
      });
      fs.startWriteStruct(key, cv::FileNode::SEQ | (scalars ? cv::FileNode::FLOW : 0));
      for (const StorageNode& item : node.items) emit(fs, std::string(), item);
      fs.endWriteStruct();
      break;
    }
    case StorageNode::Kind::kInt:
      cv::write(fs, key, node.integer);
      break;
    case StorageNode::Kind::kReal:
      cv::write(fs, key, node.real);
      break;
    case StorageNode::Kind::kString:
      cv::write(fs, key, node.text);
      break;
  }
}

}  // namespace

StorageNode parse_yaml_tree(std::string_view text, const std::string& source) {
  StorageNode root = BlockParser(text, source).parse();
  check_unique_keys(root, source);
  return root;
}

StorageNode json_to_tree(const Json& json, const std::string& source) {
  const ScalarReader scalars(source);
  StorageNode node;
  if (json.is_object()) {
    for (const auto& [key, value] : json.items()) {
      if (key == "type_id" && value.is_string()) {
        node.tag = value.get<std::string>();
        if (node.tag != "opencv-matrix" && node.tag != "opencv-nd-matrix")
          scalars.fail(0, "unsupported type_id '" + node.tag + "' (only opencv-matrix is read)");
        continue;
      }
      if (key.empty() || !is_key_start(key[0]) || !std::all_of(key.begin(), key.end(), is_key_char))
        scalars.fail(0, "key '" + key.substr(0, 80) +
                            "' is not a FileStorage key (a letter or '_', then letters, digits, "
                            "'_' or '-')");
      node.keys.push_back(key);
      node.values.push_back(json_to_tree(value, source));
    }
  } else if (json.is_array()) {
    node.kind = StorageNode::Kind::kSeq;
    for (const Json& item : json) node.items.push_back(json_to_tree(item, source));
  } else if (json.is_number_integer()) {
    const bool fits = json.is_number_unsigned()
                          ? json.get<std::uint64_t>() <=
                                static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                          : json.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                                json.get<std::int64_t>() <= std::numeric_limits<int>::max();
    if (!fits) scalars.fail(0, "integer " + json.dump() + " is outside the range of int");
    node.kind = StorageNode::Kind::kInt;
    node.integer = json.get<int>();
  } else if (json.is_number()) {
    node.kind = StorageNode::Kind::kReal;
    node.real = json.get<double>();
  } else if (json.is_string()) {
    node = scalars.string(json.get_ref<const std::string&>(), 0);
  } else {
    scalars.fail(0, "JSON " + std::string(json.type_name()) + " has no FileStorage equivalent");
  }
  return node;
}

std::string emit_with_opencv(const StorageNode& root) {
  cv::FileStorage fs(
      ".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  for (std::size_t i = 0; i < root.keys.size(); ++i) emit(fs, root.keys[i], root.values[i]);
  return fs.releaseAndGetString();
}

}  // namespace onlinesurg::io::detail

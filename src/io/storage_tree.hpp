#pragma once
/// A FileStorage document as a plain tree, read by the project's own strict parsers, and written
/// back through OpenCV's emitter: cv::FileStorage then only ever parses text OpenCV itself wrote.
/// OpenCV 4.6's YAML parser loops forever or crashes on many malformed inputs (fuzzer findings of
/// issue 14, a new one each long run); a strict reader of the subset OpenCV writes and people
/// write by hand closes that class instead of one pattern at a time. Private to src/io.

#include <cstddef>
#include <opencv2/core/persistence.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "onlinesurg/io/json.hpp"

namespace onlinesurg::io::detail {

/// One node: a mapping (ordered, keys unique), a sequence, or a scalar (int, real, string).
struct StorageNode {
  enum class Kind { kMap, kSeq, kInt, kReal, kString };
  Kind kind = Kind::kMap;
  std::string tag;  ///< a mapping's type, e.g. "opencv-matrix" (from `!!opencv-matrix`)
  int integer = 0;
  double real = 0.0;
  std::string text;
  std::vector<std::string> keys;    ///< of a mapping, in file order
  std::vector<StorageNode> values;  ///< of a mapping, values[i] under keys[i]
  std::vector<StorageNode> items;   ///< of a sequence
};

/// Parses the YAML subset of FileStorage: an optional `%YAML:1.x` directive and `---` marker,
/// block mappings and sequences by indentation (compact `- key: v` items too), flow `[...]` and
/// `{...}` spanning lines, plain and quoted scalars, comments, the `!!opencv-matrix` and
/// `!!opencv-nd-matrix` tags. Refuses, naming `source` and the line, everything else: anchors,
/// aliases, other tags, block scalars, multi-line plain scalars, keys OpenCV cannot write,
/// duplicate keys, integers outside int, reals outside double, non-ASCII or control characters
/// in strings, nesting deeper than input_limits().max_nesting_depth. The root is a mapping.
[[nodiscard]] StorageNode parse_yaml_tree(std::string_view text, const std::string& source);

/// The same tree of a parsed JSON document as OpenCV writes JSON (`"type_id"` holds the tag).
[[nodiscard]] StorageNode json_to_tree(const Json& json, const std::string& source);

/// The tree as YAML text written by cv::FileStorage's own emitter.
[[nodiscard]] std::string emit_with_opencv(const StorageNode& root);

}  // namespace onlinesurg::io::detail

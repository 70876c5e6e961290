#pragma once
/// OpenCV FileStorage YAML (the format of OpenCV's calibration tools), with clear errors.

#include <filesystem>
#include <functional>
#include <opencv2/core/persistence.hpp>
#include <string>

namespace onlinesurg::io {

enum class StorageFormat { kYaml, kJson, kXml };

/// Parses FileStorage text; `source` names the origin in errors. YAML and JSON are read by the
/// project's own strict parsers (the YAML subset OpenCV writes and people write by hand: block
/// and flow mappings and sequences, plain and quoted scalars, comments, `!!opencv-matrix`; JSON
/// through parse_json), and OpenCV then parses only its own emitter's text of the result: its
/// YAML parser hangs or crashes on malformed text (fuzzer findings, issue 14). Anything outside
/// the subset (anchors, aliases, other tags, block scalars, several documents, non-ASCII strings)
/// is an InputError naming the line. XML is checked (declaration, root, nesting) before OpenCV
/// parses it. Also refused: an empty text, nesting deeper than
/// input_limits().max_nesting_depth, integers outside int, duplicate keys.
[[nodiscard]] cv::FileStorage parse_storage(const std::string& text, StorageFormat format,
                                            const std::string& source);
/// Opens a YAML/XML/JSON FileStorage (by extension; YAML otherwise) for reading, bounded by
/// input_limits().max_file_bytes; throws InputError when missing or malformed, as parse_storage.
[[nodiscard]] cv::FileStorage open_storage(const std::filesystem::path& path);

/// Reads matrix `key` as CV_64F; throws InputError naming `source` and the key when it is
/// missing, not a matrix, not of `rows`×`cols` (0 = any), not one channel, or holds NaN/Inf; the
/// stated size is checked against the data before OpenCV allocates it.
[[nodiscard]] cv::Mat read_matrix(const cv::FileStorage& storage, const std::string& key, int rows,
                                  int cols, const std::string& source);
/// As above for a node found otherwise (e.g. inside a sequence); `key` names it in errors.
[[nodiscard]] cv::Mat read_matrix(const cv::FileNode& node, const std::string& key, int rows,
                                  int cols, const std::string& source);
/// Reads the integer `key`; throws InputError when missing or not an integer.
[[nodiscard]] int read_int(const cv::FileStorage& storage, const std::string& key,
                           const std::string& source);

/// Writes a FileStorage document atomically: `write` fills it, the YAML text is then committed.
void write_storage(const std::filesystem::path& path,
                   const std::function<void(cv::FileStorage&)>& write);

}  // namespace onlinesurg::io

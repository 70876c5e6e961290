#pragma once
/// JSON files through nlohmann_json, with errors that name the file and the field.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace onlinesurg::io {

using Json = nlohmann::json;

/// Parses JSON text; `source` names the origin in errors. Throws InputError when the text is
/// empty or malformed, holds a number out of range (1e400), a duplicate key in one object, or
/// nests deeper than input_limits().max_nesting_depth (refused while parsing, so no deep tree is
/// ever built: copying one recursively would overflow the stack).
[[nodiscard]] Json parse_json(std::string_view text, const std::string& source);
/// Reads (bounded by input_limits().max_file_bytes) and parses a JSON file, as parse_json.
[[nodiscard]] Json read_json(const std::filesystem::path& path);
/// Writes JSON (indented by 2) atomically.
void write_json(const std::filesystem::path& path, const Json& value);

/// The member `key` of object `object`, required; throws InputError naming `source` and the key
/// when it is missing or has the wrong type. Integer types take only integral numbers within the
/// type's range (7.9, -1 for an unsigned, 1e10 for an int are refused with the value).
template <typename T>
[[nodiscard]] T json_get(const Json& object, const std::string& key, const std::string& source);
/// The member `key` of object `object` by reference (no copy of a subtree), required; throws
/// InputError naming `source` and the key when `object` is not an object or lacks `key`.
[[nodiscard]] const Json& json_at(const Json& object, const std::string& key,
                                  const std::string& source);
/// The member `key` or `fallback` when absent; a present value of the wrong type is an error.
template <typename T>
[[nodiscard]] T json_get_or(const Json& object, const std::string& key, const T& fallback,
                            const std::string& source);

}  // namespace onlinesurg::io

#include "onlinesurg/io/detail/json_impl.hpp"

#pragma once
/// JSON files through nlohmann_json, with errors that name the file and the field.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace onlinesurg::io {

using Json = nlohmann::json;

/// Reads and parses a JSON file. Throws InputError naming the file and the parse position.
[[nodiscard]] Json read_json(const std::filesystem::path& path);
/// Writes JSON (indented by 2) atomically.
void write_json(const std::filesystem::path& path, const Json& value);

/// The member `key` of object `object`, required; throws InputError naming `source` and the key
/// when it is missing or has the wrong type.
template <typename T>
[[nodiscard]] T json_get(const Json& object, const std::string& key, const std::string& source);
/// The member `key` or `fallback` when absent; a present value of the wrong type is an error.
template <typename T>
[[nodiscard]] T json_get_or(const Json& object, const std::string& key, const T& fallback,
                            const std::string& source);

}  // namespace onlinesurg::io

#include "onlinesurg/io/detail/json_impl.hpp"

#pragma once
/// Reading whole files and writing them atomically (temp file in the same folder + rename), so a
/// reader never sees a half-written output and an interrupted run never destroys an old one.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace onlinesurg::io {

/// Reads a whole file; throws InputError naming the path when it is missing or unreadable.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

/// Writes `bytes` to `path` atomically. Throws IoError when the folder is not writable.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// Streams into a temporary file that replaces `path` only when `write` returns normally.
void write_file_atomic(const std::filesystem::path& path,
                       const std::function<void(std::ostream&)>& write);

/// Throws InvalidArgument when `output` names the same file as `input` (inputs are never
/// overwritten); both may not exist yet.
void check_not_same_file(const std::filesystem::path& input, const std::filesystem::path& output);

}  // namespace onlinesurg::io

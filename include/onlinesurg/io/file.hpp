#pragma once
/// Reading whole files and writing them atomically (temp file in the same folder + rename), so a
/// reader never sees a half-written output and an interrupted run never destroys an old one.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace onlinesurg::io {

/// Reads a whole file; throws InputError naming the path when it is missing or unreadable.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

/// Writes `bytes` to `path` atomically. Throws IoError when the folder is not writable. The
/// temporary file `.onlinesurg-<hash>-<pid>-<random>.tmp` beside `path` has a fixed length (names
/// up to NAME_MAX work); leftovers of killed runs (writer pid gone) are removed on the first write
/// into a folder.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// Once per folder and process: removes the temporary files of write_file_atomic whose writer no
/// longer runs (a killed run), so they do not pile up; files of live writers are kept.
/// write_file_atomic calls it for its folder; callers that stage outputs elsewhere call it too.
void remove_leftover_temp_files(const std::filesystem::path& folder);

/// Streams into a temporary file that replaces `path` only when `write` returns normally.
void write_file_atomic(const std::filesystem::path& path,
                       const std::function<void(std::ostream&)>& write);

/// The entries of a folder the caller reads as input, sorted by path. Throws InputError naming the
/// folder and the reason when it is missing, not a folder or unreadable (instead of a raw
/// std::filesystem error, which the CLI would report as a failure, not as bad input).
[[nodiscard]] std::vector<std::filesystem::directory_entry> list_folder(
    const std::filesystem::path& folder);

/// Throws InvalidArgument when `output` names the same file as `input` (inputs are never
/// overwritten); both may not exist yet.
void check_not_same_file(const std::filesystem::path& input, const std::filesystem::path& output);

}  // namespace onlinesurg::io

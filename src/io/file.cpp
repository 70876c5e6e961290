#include "onlinesurg/io/file.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <sstream>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"

namespace onlinesurg::io {
namespace fs = std::filesystem;

namespace {
/// Refuses devices and sockets (`/dev/zero` would be read forever); regular files and FIFOs (a
/// shell's `<(...)`) are read, both bounded by max_file_bytes.
void check_readable_kind(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(path.string(), "no such file");
  if (fs::is_directory(status)) throw InputError(path.string(), "is a directory, expected a file");
  if (!fs::is_regular_file(status) && !fs::is_fifo(status)) {
    throw InputError(path.string(), "is not a regular file (a device or socket)");
  }
  if (fs::is_regular_file(status)) {
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec)
      check_limit(size, input_limits().max_file_bytes, path.string(), "file bytes",
                  "max_file_bytes");
  }
}
}  // namespace

std::string read_file(const fs::path& path) {
  check_readable_kind(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), std::string("cannot open: ") + std::strerror(errno));
  // Read at most limit + 1 bytes, so a file that grows (or a FIFO) cannot exhaust memory.
  const std::uint64_t limit = input_limits().max_file_bytes;
  std::string content;
  char buffer[1 << 16];
  while (in && content.size() <= limit) {
    const auto want = static_cast<std::streamsize>(
        std::min<std::uint64_t>(sizeof buffer, limit + 1 - content.size()));
    in.read(buffer, want);
    content.append(buffer, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw InputError(path.string(), "read failed");
  check_limit(content.size(), limit, path.string(), "file bytes", "max_file_bytes");
  return content;
}

namespace {

/// Temporary files are named `.onlinesurg-<hash of the name, 16 hex>-<pid>-<random, 8 hex>.tmp`:
/// at most 48 bytes whatever the target's name (a name of 255 bytes still works, NAME_MAX), and
/// the pid tells a leftover of a killed run from a file a live writer is still filling.
constexpr std::string_view kTempPrefix = ".onlinesurg-";
constexpr std::string_view kTempSuffix = ".tmp";

fs::path temp_name(const fs::path& target) {
  char name[64];
  std::random_device entropy;
  std::snprintf(name, sizeof name, ".onlinesurg-%016llx-%ld-%08x.tmp",
                static_cast<unsigned long long>(std::hash<std::string>{}(target.filename())),
                static_cast<long>(::getpid()), static_cast<unsigned>(entropy()));
  return target.parent_path() / name;
}

bool all_of(std::string_view text, const char* allowed) {
  return !text.empty() && text.find_first_not_of(allowed) == std::string_view::npos;
}

/// The pid of a temporary file's writer: `.onlinesurg-<hash>-<pid>-<rand>.tmp` (this version) or
/// `.NAME.tmp<pid>-<rand>` (earlier versions); 0 when `name` has neither form.
long temp_writer_pid(std::string_view name) {
  std::string_view pid, tail;
  constexpr const char* kDigits = "0123456789";
  if (name.starts_with(kTempPrefix) && name.ends_with(kTempSuffix)) {
    name.remove_prefix(kTempPrefix.size());
    name.remove_suffix(kTempSuffix.size());
    const std::size_t a = name.find('-'), b = name.rfind('-');
    if (a != 16 || b == a || !all_of(name.substr(0, 16), "0123456789abcdef")) return 0;
    pid = name.substr(a + 1, b - a - 1);
    tail = name.substr(b + 1);
    if (!all_of(tail, "0123456789abcdef")) return 0;
  } else if (name.starts_with(".")) {
    const std::size_t tmp = name.rfind(".tmp"), dash = name.rfind('-');
    if (tmp == std::string_view::npos || tmp < 2 || dash == std::string_view::npos || dash < tmp)
      return 0;
    pid = name.substr(tmp + 4, dash - tmp - 4);
    tail = name.substr(dash + 1);
    if (!all_of(tail, kDigits)) return 0;
  }
  if (!all_of(pid, kDigits) || pid.size() > 9) return 0;
  return std::stol(std::string(pid));
}

bool process_is_gone(long pid) {
  return pid != static_cast<long>(::getpid()) && ::kill(static_cast<pid_t>(pid), 0) != 0 &&
         errno == ESRCH;
}

}  // namespace

void remove_leftover_temp_files(const fs::path& folder) {
  static std::mutex mutex;
  static std::set<fs::path> cleaned;
  {
    const std::lock_guard lock(mutex);
    if (!cleaned.insert(folder).second) return;
  }
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const long pid = temp_writer_pid(name);
    if (pid > 0 && it->is_regular_file(ec) && process_is_gone(pid)) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

void write_file_atomic(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  const fs::path target = path.empty() ? path : fs::absolute(path);
  if (target.empty()) throw InvalidArgument("output path is empty");
  const fs::path folder = target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw IoError("cannot write '" + path.string() + "': folder '" + folder.string() +
                  "' does not exist");
  }
  if (fs::is_directory(target, ec)) {
    throw IoError("cannot write '" + path.string() + "': it is a directory");
  }
  remove_leftover_temp_files(folder);
  const fs::path temp = temp_name(target);
  try {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw IoError("cannot write '" + path.string() + "' (temporary file '" + temp.string() +
                    "'): " + std::strerror(errno));
    }
    write(out);
    out.flush();
    if (!out) throw IoError("writing '" + path.string() + "' failed: " + std::strerror(errno));
    out.close();
    fs::rename(temp, target, ec);
    if (ec) throw IoError("cannot rename onto '" + path.string() + "': " + ec.message());
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
}

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  write_file_atomic(path, [&](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

std::vector<fs::directory_entry> list_folder(const fs::path& folder) {
  std::error_code ec;
  const fs::file_status status = fs::status(folder, ec);
  if (status.type() == fs::file_type::not_found)
    throw InputError(folder.string(), "no such folder");
  if (ec) throw InputError(folder.string(), "cannot access: " + ec.message());
  if (!fs::is_directory(status)) throw InputError(folder.string(), "not a folder");
  std::vector<fs::directory_entry> entries;
  fs::directory_iterator it(folder, ec);
  for (const fs::directory_iterator end; !ec && it != end; it.increment(ec)) entries.push_back(*it);
  if (ec) throw InputError(folder.string(), "cannot list the folder: " + ec.message());
  std::sort(entries.begin(), entries.end(),
            [](const auto& a, const auto& b) { return a.path() < b.path(); });
  return entries;
}

void check_not_same_file(const fs::path& input, const fs::path& output) {
  std::error_code ec;
  const bool same = fs::exists(input, ec) && fs::exists(output, ec)
                        ? fs::equivalent(input, output, ec)
                        : fs::weakly_canonical(input, ec) == fs::weakly_canonical(output, ec);
  if (same) {
    throw InvalidArgument("output '" + output.string() + "' is the input '" + input.string() +
                          "': inputs are never overwritten");
  }
}

}  // namespace onlinesurg::io

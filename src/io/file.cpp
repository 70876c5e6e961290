#include "onlinesurg/io/file.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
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
  std::random_device entropy;
  const fs::path temp = folder / ("." + target.filename().string() + ".tmp" +
                                  std::to_string(::getpid()) + "-" + std::to_string(entropy()));
  try {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot create '" + temp.string() + "': " + std::strerror(errno));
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

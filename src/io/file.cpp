#include "onlinesurg/io/file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::io {
namespace fs = std::filesystem;

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), "no such file");
  if (fs::is_directory(path, ec))
    throw InputError(path.string(), "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), "read failed");
  return content.str();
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

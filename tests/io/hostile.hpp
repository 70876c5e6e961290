#pragma once
/// Shared helpers of the io tests on hostile input (issue 14): each input crashed, hung, wrapped a
/// value or gave a message without the file before its fix; now each is an InputError naming the
/// file.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::io::test {

/// Sets input_limits() for one test and restores the defaults afterwards.
struct ScopedLimits {
  explicit ScopedLimits(const InputLimits& limits) { input_limits() = limits; }
  ~ScopedLimits() { input_limits() = InputLimits{}; }
  ScopedLimits(const ScopedLimits&) = delete;
  ScopedLimits& operator=(const ScopedLimits&) = delete;
};

/// Runs `read` and returns the InputError's message; fails the test when nothing is thrown.
template <typename Read>
std::string input_error(Read read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

/// Writes `text` to dir/name and returns the path.
inline std::filesystem::path write(const std::filesystem::path& dir, const std::string& name,
                                   const std::string& text) {
  write_file_atomic(dir / name, text);
  return dir / name;
}

/// `depth` opening brackets followed by as many closing ones.
inline std::string nested(const std::string& open, const std::string& close, int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += open;
  for (int i = 0; i < depth; ++i) s += close;
  return s;
}

}  // namespace onlinesurg::io::test

#pragma once
/// Errors and argument checks shared by every component.
///
/// Policy (STYLE.md): precondition violations at the public API throw `InvalidArgument` naming the
/// field and the value; unreadable or malformed input files throw `InputError` (an InvalidArgument,
/// so the CLI maps both to exit code 2); failures of the environment (a write that fails, a full
/// disk) throw `IoError`. Expected per-frame failures are statuses, never exceptions.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace onlinesurg {

/// A caller passed a value outside the documented range (field and value in the message).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// An input file that cannot be read or does not parse; `path()` names the file.
class InputError : public InvalidArgument {
 public:
  InputError(std::string path, const std::string& reason)
      : InvalidArgument("'" + path + "': " + reason), path_(std::move(path)) {}
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

/// The environment failed us (cannot create, write or rename a file).
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
template <typename... Parts>
[[nodiscard]] std::string concat(const Parts&... parts) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << parts);
  return out.str();
}
}  // namespace detail

/// Throws InvalidArgument with the concatenated message unless `condition` holds.
template <typename... Parts>
void check_argument(bool condition, const Parts&... message) {
  if (!condition) throw InvalidArgument(detail::concat(message...));
}

/// Throws InvalidArgument unless `value` is finite; `name` is the field reported.
inline void check_finite(double value, const char* name) {
  if (!std::isfinite(value))
    throw InvalidArgument(detail::concat(name, " must be finite, got ", value));
}

/// Throws InvalidArgument when an Options struct's `is_valid` fails, with its reason.
template <typename Options>
void check_options(const Options& options, const char* what) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument(detail::concat(what, ": ", why));
}

/// Helper for `is_valid(std::string* why)`: stores the reason and returns false.
inline bool invalid(std::string* why, std::string reason) {
  if (why != nullptr) *why = std::move(reason);
  return false;
}

}  // namespace onlinesurg

/// Debug-only internal invariant; compiled out under NDEBUG. Never used for user input.
#ifdef NDEBUG
#define ONLINESURG_ASSERT(condition) static_cast<void>(0)
#else
#include <cassert>
#define ONLINESURG_ASSERT(condition) assert(condition)
#endif

#pragma once
/// Input limits shared by every reader and command, checked before anything is allocated, so a
/// hostile or corrupt input is refused with the limit named instead of exhausting memory, the
/// stack or time. One place (issue 14): readers and commands call `check_limit` with these fields.
///
/// Thread safety: `input_limits()` is meant to be set once at start-up (the CLI does it from
/// its `--max-*` options) and only read afterwards; changing it while readers run is a data race.

#include <cstdint>
#include <string>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg {

struct InputLimits {
  /// Default 512 MiB. Any file read whole (text formats, images, PFM). Range ≥ 1.
  std::uint64_t max_file_bytes = std::uint64_t{512} << 20;
  /// Default 64. Nesting levels of JSON, YAML and XML documents (arrays and objects). Range ≥ 2.
  int max_nesting_depth = 64;
  /// Default 40,000,000 px (e.g. 8K UHD ×4). Pixels of one image, read from its header before
  /// decoding. Range ≥ 1.
  std::uint64_t max_image_pixels = 40'000'000;
  /// Default 32,768 px. Width or height of any image or camera resolution. Range ≥ 1.
  int max_image_side = 32'768;
  /// Default 10,000,000. Items of one collection read from a file or requested by a count option:
  /// CSV rows, points, GCPs, hand-eye stations, demonstrations, users, HMM states. Range ≥ 1.
  std::uint64_t max_items = 10'000'000;

  [[nodiscard]] bool is_valid(std::string* why) const {
    if (max_file_bytes < 1) return invalid(why, "max_file_bytes must be >= 1");
    if (max_nesting_depth < 2) return invalid(why, "max_nesting_depth must be >= 2");
    if (max_image_pixels < 1) return invalid(why, "max_image_pixels must be >= 1");
    if (max_image_side < 1) return invalid(why, "max_image_side must be >= 1");
    if (max_items < 1) return invalid(why, "max_items must be >= 1");
    return true;
  }
};

/// The process-wide limits every reader consults (see the thread-safety note above).
[[nodiscard]] inline InputLimits& input_limits() {
  static InputLimits limits;
  return limits;
}

/// Throws InputError(source, ...) naming the limit when `value` exceeds `limit`; `what` says what
/// was counted ("image pixels", "CSV rows") and `name` the InputLimits field (or option) to raise.
inline void check_limit(std::uint64_t value, std::uint64_t limit, const std::string& source,
                        const std::string& what, const std::string& name) {
  if (value <= limit) return;
  throw InputError(source,
                   detail::concat(what, " ", value, " exceed the limit ", name, " = ", limit));
}

}  // namespace onlinesurg

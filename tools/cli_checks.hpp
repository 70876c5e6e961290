#pragma once
/// Validators of numeric options (issue 14). CLI11's own CLI::Range lets NaN through, and an
/// option bound to an unsigned 64-bit integer takes "-1" as 2^64 - 1 (strtoull); these refuse
/// both with the option's name (CLI11 reports a failed check as a usage error, exit 2).
#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace onlinesurg::cli {

/// A finite number in [lo, hi] (NaN, ±inf and text refused). For integer options CLI11 then
/// refuses anything that is not an integer of the option's type.
inline CLI::Validator in_range(double lo, double hi) {
  std::ostringstream description;
  description << "in [" << lo << ", " << hi << "]";
  const std::string range = description.str();
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value) || value < lo ||
            value > hi) {
          return "'" + text + "' is not a finite number " + range;
        }
        return {};
      },
      range, "IN_RANGE");
}

/// A finite number > 0 (up to hi).
inline CLI::Validator positive(double hi = 1e300) {
  std::ostringstream description;
  description << "in (0, " << hi << "]";
  const std::string range = description.str();
  return CLI::Validator(
      [hi, range](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value) || !(value > 0) ||
            value > hi) {
          return "'" + text + "' is not a finite number " + range;
        }
        return {};
      },
      range, "POSITIVE");
}

/// A seed: decimal digits only, at most 2^64 - 1 ("-1" would wrap to 2^64 - 1).
inline CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        // Leading zeros too: CLI11 would read "010" as octal 8.
        if (text.empty() || ec != std::errc() || ptr != end ||
            (text.size() > 1 && text[0] == '0')) {
          return "'" + text + "' is not a seed (a decimal integer in [0, 18446744073709551615])";
        }
        return {};
      },
      "integer in [0, 2^64-1]", "SEED");
}

}  // namespace onlinesurg::cli

#pragma once
/// Validators of numeric options (issue 14). CLI11's own CLI::Range lets NaN through, and an
/// option bound to an unsigned 64-bit integer takes "-1" as 2^64 - 1 (strtoull); these refuse
/// both with the option's name (CLI11 reports a failed check as a usage error, exit 2).
#include <CLI/CLI.hpp>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "onlinesurg/core/error.hpp"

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

/// An option bound to an enum field, parsed by name with CLI::CheckedTransformer (a bad name is a
/// usage error naming the option and the choices, exit 2); --help shows the field's current value
/// (the library's default) by name.
template <typename Enum>
CLI::Option* add_enum_option(CLI::App& command, const std::string& name, Enum& field,
                             const std::vector<std::pair<std::string, Enum>>& names,
                             const std::string& description) {
  std::string choices;
  for (const auto& [text, value] : names) choices += (choices.empty() ? "" : ", ") + text;
  CLI::Option* option =
      command.add_option(name, field, description)
          ->transform(CLI::CheckedTransformer(names).description("in {" + choices + "}"))
          ->type_name("TEXT");
  for (const auto& [text, value] : names)
    if (value == field) option->default_str(text);
  return option;
}

/// Leaves the range checks to the library: throws InvalidArgument (exit 2) with the reason
/// `options.is_valid` gives, each field name in it followed by the option that sets it
/// ("word_size (--word) must be in [1, 16], got 17"). `option_of_field`: {field, option} pairs.
template <typename Options>
void require_valid(
    const Options& options,
    const std::vector<std::pair<std::string_view, std::string_view>>& option_of_field = {}) {
  std::string why;
  if (options.is_valid(&why)) return;
  for (const auto& [field, option] : option_of_field) {
    const std::size_t at = why.find(field);
    const std::size_t end = at + field.size();
    const auto word = [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    };
    if (at == std::string::npos || (at > 0 && word(why[at - 1])) ||
        (end < why.size() && word(why[end])))
      continue;
    why.insert(end, " (" + std::string(option) + ")");
  }
  throw InvalidArgument(why);
}

}  // namespace onlinesurg::cli

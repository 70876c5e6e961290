#pragma once
/// One table instead of a switch per enum for the `to_string` of enums whose enumerators are
/// 0, 1, …, N−1 in declaration order (the result vocabulary of CONTRIBUTING.md).
#include <cstddef>

namespace onlinesurg {

/// The name of `value` in `names`, which lists the enumerators in declaration order; "unknown"
/// for a value outside the table (a cast integer). Each enum's test checks every enumerator, so a
/// table out of step with its enum fails there.
template <typename Enum, std::size_t N>
[[nodiscard]] constexpr const char* enum_name(Enum value, const char* const (&names)[N]) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : "unknown";
}

}  // namespace onlinesurg

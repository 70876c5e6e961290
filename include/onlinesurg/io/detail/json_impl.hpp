#pragma once
#include <cmath>
#include <limits>
#include <type_traits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::io {
namespace detail {
using onlinesurg::detail::concat;  // io::detail must not hide the shared helper

/// `value` as the integer type T, refusing fractions, negatives for unsigned types and values
/// outside T's range (nlohmann's get<T>() would truncate, wrap or overflow silently).
template <typename T>
T json_integer(const Json& value, const std::string& key, const std::string& source) {
  const auto refuse = [&](const char* why) -> T {
    throw InputError(source, "field '" + key + "' " + why + ", got " + value.dump());
  };
  constexpr auto lo = std::numeric_limits<T>::min();
  constexpr auto hi = std::numeric_limits<T>::max();
  if (value.is_number_unsigned()) {
    const auto v = value.get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(hi)) return refuse("is out of range");
    return static_cast<T>(v);
  }
  if (value.is_number_integer()) {
    const auto v = value.get<std::int64_t>();
    if (std::is_unsigned_v<T> && v < 0) return refuse("must not be negative");
    if constexpr (std::is_signed_v<T>) {
      if (v < static_cast<std::int64_t>(lo) || v > static_cast<std::int64_t>(hi))
        return refuse("is out of range");
    } else if (static_cast<std::uint64_t>(v) > static_cast<std::uint64_t>(hi)) {
      return refuse("is out of range");
    }
    return static_cast<T>(v);
  }
  if (value.is_number_float()) {
    const double v = value.get<double>();
    if (v != std::floor(v)) return refuse("must be an integer");
    if (std::is_unsigned_v<T> && v < 0) return refuse("must not be negative");
    // 2^63 and 2^64 are exact doubles; compare against them rather than the rounded max.
    if (v < static_cast<double>(lo) || v >= 2.0 * (static_cast<double>(hi / 2 + 1)))
      return refuse("is out of range");
    return static_cast<T>(v);
  }
  throw InputError(source, "field '" + key + "' has the wrong type (" + value.type_name() +
                               "), expected an integer");
}

}  // namespace detail

template <typename T>
T json_get(const Json& object, const std::string& key, const std::string& source) {
  if (!object.is_object()) throw InputError(source, "expected a JSON object holding '" + key + "'");
  const auto it = object.find(key);
  if (it == object.end()) throw InputError(source, "missing field '" + key + "'");
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    return detail::json_integer<T>(*it, key, source);
  } else {
    try {
      return it->template get<T>();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(source, "field '" + key + "' has the wrong type (" + it->type_name() + ")");
    }
  }
}

template <typename T>
T json_get_or(const Json& object, const std::string& key, const T& fallback,
              const std::string& source) {
  if (!object.is_object() || !object.contains(key)) return fallback;
  return json_get<T>(object, key, source);
}

}  // namespace onlinesurg::io

#pragma once
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::io {

template <typename T>
T json_get(const Json& object, const std::string& key, const std::string& source) {
  if (!object.is_object()) throw InputError(source, "expected a JSON object holding '" + key + "'");
  const auto it = object.find(key);
  if (it == object.end()) throw InputError(source, "missing field '" + key + "'");
  try {
    return it->template get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, "field '" + key + "' has the wrong type (" + it->type_name() + ")");
  }
}

template <typename T>
T json_get_or(const Json& object, const std::string& key, const T& fallback,
              const std::string& source) {
  if (!object.is_object() || !object.contains(key)) return fallback;
  return json_get<T>(object, key, source);
}

}  // namespace onlinesurg::io

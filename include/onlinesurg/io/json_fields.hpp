#pragma once
/// Reading described objects (scene files, program files) from JSON with errors that name the
/// file, the object's place in it and the field: which keys an object may hold, and vectors of a
/// fixed size.

#include <Eigen/Core>
#include <initializer_list>
#include <string>

#include "onlinesurg/io/json.hpp"

namespace onlinesurg::io {

/// Throws InputError naming `source` and `where` (e.g. "objects[2].material") when `object` is
/// not a JSON object or holds a key outside `allowed` (the message lists the allowed keys): a
/// misspelt key silently falling back to its default is the error this catches.
void json_check_keys(const Json& object, std::initializer_list<const char*> allowed,
                     const std::string& where, const std::string& source);

/// The member `key` as three finite numbers, or `fallback` when absent; InputError naming
/// `where` and the key otherwise.
[[nodiscard]] Eigen::Vector3d json_vec3_or(const Json& object, const std::string& key,
                                           const Eigen::Vector3d& fallback,
                                           const std::string& where, const std::string& source);

}  // namespace onlinesurg::io

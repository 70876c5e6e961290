#include "onlinesurg/io/json.hpp"

#include <cmath>
#include <unordered_set>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json_fields.hpp"

namespace onlinesurg::io {
namespace {

/// Thrown from the parser callback; caught in parse_json and turned into an InputError.
struct JsonRefusal {
  std::string reason;
};

/// Parser callback state: refuses nesting deeper than max_nesting_depth while parsing (copying
/// or walking a deeper tree recursively would overflow the stack) and duplicate keys in one
/// object (nlohmann keeps the last silently, hiding a typo or an edit conflict).
class JsonGuard {
 public:
  explicit JsonGuard(int max_depth) : max_depth_(max_depth) {}

  bool operator()(int depth, Json::parse_event_t event, Json& parsed) {
    using Event = Json::parse_event_t;
    if (event == Event::object_start || event == Event::array_start) {
      if (depth + 1 > max_depth_) {
        throw JsonRefusal{
            detail::concat("nesting deeper than the limit max_nesting_depth = ", max_depth_)};
      }
      if (event == Event::object_start) keys_.emplace_back();
    } else if (event == Event::object_end) {
      keys_.pop_back();
    } else if (event == Event::key && !keys_.empty()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      if (!keys_.back().insert(key).second) throw JsonRefusal{"duplicate key '" + key + "'"};
    }
    return true;
  }

 private:
  int max_depth_;
  std::vector<std::unordered_set<std::string>> keys_;
};

}  // namespace

Json parse_json(std::string_view text, const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    throw InputError(source, "file is empty, expected a JSON document");
  }
  JsonGuard guard(input_limits().max_nesting_depth);
  try {
    return Json::parse(text, std::ref(guard));
  } catch (const JsonRefusal& e) {
    throw InputError(source, e.reason);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(source, std::string("malformed JSON: ") + e.what());
  } catch (const nlohmann::json::exception& e) {  // e.g. out_of_range 406: number overflow
    throw InputError(source, std::string("invalid JSON: ") + e.what());
  }
}

Json read_json(const std::filesystem::path& path) {
  return parse_json(read_file(path), path.string());
}

const Json& json_at(const Json& object, const std::string& key, const std::string& source) {
  if (!object.is_object()) throw InputError(source, "expected a JSON object holding '" + key + "'");
  const auto it = object.find(key);
  if (it == object.end()) throw InputError(source, "missing field '" + key + "'");
  return *it;
}

void write_json(const std::filesystem::path& path, const Json& value) {
  write_file_atomic(path, value.dump(2) + "\n");
}

void json_check_keys(const Json& object, std::initializer_list<const char*> allowed,
                     const std::string& where, const std::string& source) {
  if (!object.is_object()) throw InputError(source, where + " must be a JSON object");
  for (const auto& [key, value] : object.items()) {
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      throw InputError(source, where + ": unknown key '" + key + "' (allowed: " + list + ")");
    }
  }
}

Eigen::Vector3d json_vec3_or(const Json& object, const std::string& key,
                             const Eigen::Vector3d& fallback, const std::string& where,
                             const std::string& source) {
  if (!object.contains(key)) return fallback;
  const std::vector<double> v = json_get<std::vector<double>>(object, key, source);
  if (v.size() != 3) throw InputError(source, where + ": '" + key + "' must have 3 numbers");
  for (const double x : v) {
    if (!std::isfinite(x)) throw InputError(source, where + ": '" + key + "' must be finite");
  }
  return {v[0], v[1], v[2]};
}

}  // namespace onlinesurg::io

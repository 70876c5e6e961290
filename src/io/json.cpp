#include "onlinesurg/io/json.hpp"

#include <unordered_set>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"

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

}  // namespace onlinesurg::io

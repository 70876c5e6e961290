#include "onlinesurg/tracking/ground_truth.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"

namespace onlinesurg::tracking {
namespace fs = std::filesystem;
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

EndoVisFrame unlabelled() { return {{kNan, kNan}, kNan, {kNan, kNan}, kNan}; }

/// The last run of digits of a file name as a number; nullopt when there is none.
std::optional<long long> last_number(const std::string& name) {
  std::size_t end = name.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(name[end - 1]))) --end;
  if (end == 0) return std::nullopt;
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
  if (end - begin > 12) return std::nullopt;  // longer than any index we accept
  return std::stoll(name.substr(begin, end - begin));
}

/// Grows `frames` to hold `index`; InputError beyond kMaxGroundTruthFrame.
EndoVisFrame& frame_at(std::vector<EndoVisFrame>& frames, long long index,
                       const std::string& source, const std::string& where) {
  if (index < 0 || index > kMaxGroundTruthFrame)
    throw InputError(source, detail::concat(where, ": frame index ", index, " outside [0, ",
                                            kMaxGroundTruthFrame, "]"));
  if (frames.size() <= static_cast<std::size_t>(index))
    frames.resize(static_cast<std::size_t>(index) + 1, unlabelled());
  return frames[static_cast<std::size_t>(index)];
}

/// The tracker's quantities from one frame's labelled points (see the header).
EndoVisFrame from_points(const std::map<std::string, Eigen::Vector2d>& p) {
  EndoVisFrame f = unlabelled();
  const auto get = [&](const char* name) -> const Eigen::Vector2d* {
    const auto it = p.find(name);
    return it == p.end() ? nullptr : &it->second;
  };
  const Eigen::Vector2d* head = get("HeadPoint");
  const Eigen::Vector2d* shaft = get("ShaftPoint");
  const Eigen::Vector2d* left = get("LeftClasperPoint");
  const Eigen::Vector2d* right = get("RightClasperPoint");
  if (head) f.shaft_end = *head;
  if (left && right) f.head = 0.5 * (*left + *right);
  if (head && shaft) f.rotation = std::atan2(shaft->y() - head->y(), shaft->x() - head->x());
  if (head && left && right) {
    const Eigen::Vector2d a = *left - *head, b = *right - *head;
    f.clasper = std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b));
  }
  return f;
}

}  // namespace

std::vector<EndoVisFrame> parse_endovis_pose_json(std::string_view text, const std::string& source,
                                                  const std::string& tool) {
  const io::Json root = io::parse_json(text, source);
  if (!root.is_array())
    throw InputError(source, "expected an array of {\"filename\", \"annotations\"} entries");
  std::vector<EndoVisFrame> frames;
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < root.size(); ++i) {
    const std::string where = detail::concat("entry ", i);
    const io::Json& entry = root[i];
    const std::string name = io::json_get_or<std::string>(entry, "filename", "", source);
    const std::optional<long long> number = last_number(fs::path(name).filename().string());
    const long long index = number ? *number - 1 : static_cast<long long>(i);
    const io::Json& annotations = io::json_at(entry, "annotations", source);
    if (!annotations.is_array())
      throw InputError(source, where + ": \"annotations\" must be an array");
    std::map<std::string, Eigen::Vector2d> points;
    for (std::size_t k = 0; k < annotations.size(); ++k) {
      const std::string at = detail::concat(source, ": ", where, " annotation ", k);
      const io::Json& a = annotations[k];
      if (io::json_get<std::string>(a, "id", at) != tool) continue;
      const std::string cls = io::json_get<std::string>(a, "class", at);
      const Eigen::Vector2d xy(io::json_get<double>(a, "x", at), io::json_get<double>(a, "y", at));
      if (!xy.allFinite()) throw InputError(source, where + ": " + cls + " is not finite");
      if (!points.emplace(cls, xy).second)
        throw InputError(source, detail::concat(where, ": ", cls, " of ", tool, " given twice"));
    }
    EndoVisFrame& f = frame_at(frames, index, source, where);
    if (points.empty()) continue;
    f = from_points(points);
    ++labelled;
  }
  if (labelled == 0) throw InputError(source, "no annotation of instrument '" + tool + "'");
  return frames;
}

std::vector<EndoVisFrame> read_endovis_pose_json(const fs::path& path, const std::string& tool) {
  return parse_endovis_pose_json(io::read_file(path), path.string(), tool);
}

std::vector<EndoVisFrame> parse_tip_csv(std::string_view text, const std::string& source) {
  const io::CsvTable table =
      io::parse_csv(text, source, {.allow_header = true, .allow_non_finite = true});
  if (table.header.empty())
    throw InputError(source, "a header naming the columns (tip_x, tip_y, ...) is required");
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const std::string& name = table.header[c];
    static const char* const kKnown[] = {"frame",       "tip_x",    "tip_y",  "shaft_end_x",
                                         "shaft_end_y", "rotation", "clasper"};
    if (std::find_if(std::begin(kKnown), std::end(kKnown),
                     [&](const char* k) { return name == k; }) == std::end(kKnown))
      throw InputError(source, "unknown column '" + name + "'");
    if (!column.emplace(name, c).second)
      throw InputError(source, "column '" + name + "' given twice");
  }
  if (!column.count("tip_x") || !column.count("tip_y"))
    throw InputError(source, "columns tip_x and tip_y are required");
  const auto value = [&](const std::vector<double>& row, const char* name) {
    const auto it = column.find(name);
    return it == column.end() ? kNan : row[it->second];
  };
  std::vector<EndoVisFrame> frames;
  std::vector<bool> seen;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const std::vector<double>& row = table.rows[i];
    const std::string where = detail::concat("data line ", i + 1);
    double index = static_cast<double>(i);
    if (column.count("frame")) {
      index = value(row, "frame");
      if (!(std::isfinite(index) && index == std::floor(index)))
        throw InputError(source, detail::concat(where, ": frame must be an integer, got ", index));
      // Range-checked before the conversion (a double beyond long long does not convert).
      if (index < 0.0 || index > kMaxGroundTruthFrame)
        throw InputError(source, detail::concat(where, ": frame index ", index, " outside [0, ",
                                                kMaxGroundTruthFrame, "]"));
    }
    EndoVisFrame& f = frame_at(frames, static_cast<long long>(index), source, where);
    seen.resize(frames.size(), false);
    if (seen[static_cast<std::size_t>(index)])
      throw InputError(source, detail::concat(where, ": frame ", index, " given twice"));
    seen[static_cast<std::size_t>(index)] = true;
    f.head = {value(row, "tip_x"), value(row, "tip_y")};
    f.shaft_end = {value(row, "shaft_end_x"), value(row, "shaft_end_y")};
    f.rotation = value(row, "rotation");
    f.clasper = value(row, "clasper");
  }
  return frames;
}

std::vector<EndoVisFrame> read_tip_csv(const fs::path& path) {
  return parse_tip_csv(io::read_file(path), path.string());
}

std::vector<EndoVisFrame> read_ground_truth(const fs::path& path, const std::string& tool) {
  std::string extension = path.extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".json") return read_endovis_pose_json(path, tool);
  const std::string text = io::read_file(path);
  const io::CsvTable head = io::parse_csv(text.substr(0, text.find('\n')), path.string(),
                                          {.allow_header = true, .allow_non_finite = true});
  for (const std::string& name : head.header)
    if (name == "tip_x") return parse_tip_csv(text, path.string());
  return read_endovis_csv(path);
}

}  // namespace onlinesurg::tracking

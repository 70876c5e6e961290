#include "onlinesurg/gesture/trajectory.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr int kCsvColumns = 15;

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

void check_trajectory(const Trajectory& trajectory, const std::string& source) {
  for (std::size_t n = 0; n < trajectory.samples.size(); ++n) {
    const TrajectorySample& s = trajectory.samples[n];
    if (!std::isfinite(s.time_s)) {
      throw InvalidArgument(detail::concat(source, ": sample ", n, " has a non-finite timestamp"));
    }
    for (const InstrumentState& i : s.instrument) {
      if (!finite(i.position_mm) || !finite(i.force_n) || !std::isfinite(i.gripper)) {
        throw InvalidArgument(detail::concat(source, ": sample ", n, " has a non-finite value"));
      }
    }
    if (n > 0 && s.time_s < trajectory.samples[n - 1].time_s) {
      throw InvalidArgument(detail::concat(source, ": timestamp goes backwards at sample ", n, " (",
                                           trajectory.samples[n - 1].time_s, " s -> ", s.time_s,
                                           " s)"));
    }
  }
}

Trajectory parse_trajectory_csv(std::string_view text, const std::string& source) {
  const io::CsvTable table = io::parse_csv(text, source, {.expected_columns = kCsvColumns});
  if (table.rows.empty()) throw InputError(source, "no trajectory samples");
  Trajectory t;
  t.samples.reserve(table.rows.size());
  for (const auto& row : table.rows) {
    TrajectorySample s;
    s.time_s = row[0];
    for (int i = 0; i < 2; ++i) {
      const std::size_t o = 1 + 7 * static_cast<std::size_t>(i);
      InstrumentState& st = s.instrument[static_cast<std::size_t>(i)];
      st.position_mm = {row[o], row[o + 1], row[o + 2]};
      st.force_n = {row[o + 3], row[o + 4], row[o + 5]};
      st.gripper = row[o + 6];
    }
    t.samples.push_back(s);
  }
  try {
    check_trajectory(t, source);
  } catch (const InvalidArgument& e) {
    throw InputError(source, e.what());
  }
  return t;
}

Trajectory read_trajectory_csv(const std::filesystem::path& path) {
  return parse_trajectory_csv(io::read_file(path), path.string());
}

io::CsvTable trajectory_table(const Trajectory& trajectory) {
  io::CsvTable table;
  table.header = {"t",  "lx", "ly", "lz",  "lfx", "lfy", "lfz", "lg",
                  "rx", "ry", "rz", "rfx", "rfy", "rfz", "rg"};
  for (const TrajectorySample& s : trajectory.samples) {
    std::vector<double> row{s.time_s};
    for (const InstrumentState& i : s.instrument) {
      row.insert(row.end(), {i.position_mm.x(), i.position_mm.y(), i.position_mm.z(), i.force_n.x(),
                             i.force_n.y(), i.force_n.z(), i.gripper});
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

void write_trajectory_csv(const std::filesystem::path& path, const Trajectory& trajectory) {
  io::write_csv(path, trajectory_table(trajectory));
}

bool JigsawsOptions::is_valid(std::string* why) const {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) {
    return invalid(why, detail::concat("rate_hz must be > 0, got ", rate_hz));
  }
  if (!(position_scale > 0) || !std::isfinite(position_scale)) {
    return invalid(why, detail::concat("position_scale must be > 0, got ", position_scale));
  }
  if (!std::isfinite(gripper_closed_below))
    return invalid(why, "gripper_closed_below must be finite");
  return true;
}

Trajectory parse_jigsaws_kinematics(std::string_view text, const std::string& source,
                                    const JigsawsOptions& options) {
  check_options(options, "JigsawsOptions");
  const io::CsvTable table =
      io::parse_csv(text, source, {.expected_columns = 76, .allow_header = false});
  if (table.rows.empty()) throw InputError(source, "no kinematics lines");
  Trajectory t;
  t.samples.reserve(table.rows.size());
  for (std::size_t n = 0; n < table.rows.size(); ++n) {
    const auto& row = table.rows[n];
    TrajectorySample s;
    s.time_s = static_cast<double>(n) / options.rate_hz;
    const std::size_t base[2] = {38, 57};  // 0-based first column of slave left / right
    for (int i = 0; i < 2; ++i) {
      const std::size_t b = base[i];
      InstrumentState& st = s.instrument[static_cast<std::size_t>(i)];
      st.position_mm = options.position_scale * Eigen::Vector3d(row[b], row[b + 1], row[b + 2]);
      st.gripper = row[b + 18] < options.gripper_closed_below ? 1.0 : 0.0;
      if (!st.position_mm.allFinite()) {  // NaN/Inf in the file, or 1e308 x position_scale
        throw InputError(
            source, detail::concat("line ", n + 1, ": slave ", i == 0 ? "left" : "right",
                                   " position (columns ", b + 1, "-", b + 3,
                                   ") is not finite after scaling by ", options.position_scale));
      }
    }
    t.samples.push_back(s);
  }
  return t;
}

Trajectory read_jigsaws_kinematics(const std::filesystem::path& path,
                                   const JigsawsOptions& options) {
  return parse_jigsaws_kinematics(io::read_file(path), path.string(), options);
}

std::vector<JigsawsSegment> parse_jigsaws_transcription(std::string_view text,
                                                        const std::string& source) {
  std::vector<JigsawsSegment> segments;
  std::istringstream in{std::string(text)};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream fields(line);
    JigsawsSegment s;
    if (!(fields >> s.start_frame)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw InputError(source, detail::concat("line ", number, ": expected 'start end G#'"));
    }
    if (!(fields >> s.end_frame >> s.gesture) || s.gesture.empty() || s.gesture[0] != 'G') {
      throw InputError(source, detail::concat("line ", number, ": expected 'start end G#'"));
    }
    if (s.start_frame < 1 || s.end_frame < s.start_frame) {
      throw InputError(source, detail::concat("line ", number, ": bad frame range ", s.start_frame,
                                              "..", s.end_frame));
    }
    segments.push_back(s);
  }
  if (segments.empty()) throw InputError(source, "no segments");
  return segments;
}

std::vector<JigsawsSegment> read_jigsaws_transcription(const std::filesystem::path& path) {
  return parse_jigsaws_transcription(io::read_file(path), path.string());
}

Trajectory slice(const Trajectory& trajectory, std::size_t first, std::size_t last) {
  check_argument(first <= last && last < trajectory.size(), "slice: range ", first, "..", last,
                 " outside 0..", trajectory.size() == 0 ? 0 : trajectory.size() - 1);
  Trajectory out;
  out.samples.assign(trajectory.samples.begin() + static_cast<std::ptrdiff_t>(first),
                     trajectory.samples.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  return out;
}

}  // namespace onlinesurg::gesture

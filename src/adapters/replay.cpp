#include "onlinesurg/adapters/replay.hpp"

#include <algorithm>
#include <cmath>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/stereo_pairs.hpp"

namespace onlinesurg::adapters {

namespace fs = std::filesystem;

namespace {

/// Largest |value| of a kinematics CSV: s, rad or mm (1e6 mm = 1 km), as the tracker's joint CSV.
constexpr double kMaxCsvValue = 1e6;

Duration to_duration(double s) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}

void check_row(const fs::path& path, std::size_t row, const std::vector<double>& values,
               double previous_time) {
  for (std::size_t c = 0; c < values.size(); ++c) {
    if (!(std::abs(values[c]) <= kMaxCsvValue)) {
      throw InputError(path.string(),
                       detail::concat("data row ", row + 1, ", column ", c + 1, ": ", values[c],
                                      " is not finite or beyond ±", kMaxCsvValue));
    }
  }
  if (values[0] < previous_time) {
    throw InputError(path.string(), detail::concat("data row ", row + 1, ", column 1 (time_s): ",
                                                   values[0], " goes back in time"));
  }
}

}  // namespace

ArmRecording read_kinematics_csv(const fs::path& path, const robot::SerialChain& chain) {
  const int n = chain.dof();
  const io::CsvTable table = io::read_csv(
      path, {.expected_columns = n + 1, .allow_header = true, .allow_non_finite = true});
  if (table.rows.empty()) throw InputError(path.string(), "no kinematics rows");
  ArmRecording out;
  out.dof = n;
  out.records.reserve(table.rows.size());
  double previous = -kMaxCsvValue;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    check_row(path, r, table.rows[r], previous);
    previous = table.rows[r][0];
    ArmRecord rec;
    rec.time_s = table.rows[r][0];
    rec.joints.position = Eigen::Map<const Eigen::VectorXd>(table.rows[r].data() + 1, n);
    rec.joints.velocity = Eigen::VectorXd::Zero(n);
    rec.pose = chain.forward_kinematics(robot::JointVector(rec.joints.position));
    out.records.push_back(std::move(rec));
  }
  // q̇ by forward differences (zero at the last record and between records at the same time).
  for (std::size_t r = 0; r + 1 < out.records.size(); ++r) {
    ArmRecord& a = out.records[r];
    const ArmRecord& b = out.records[r + 1];
    const double dt = b.time_s - a.time_s;
    if (dt <= 0.0) continue;
    a.joints.velocity = (b.joints.position - a.joints.position) / dt;
    const robot::JointVector q(a.joints.position);
    a.twist = chain.jacobian_world(q) * robot::JointVector(a.joints.velocity);
  }
  return out;
}

ArmRecording read_jigsaws_arm(const fs::path& path, JigsawsArm arm,
                              const gesture::JigsawsOptions& options) {
  check_options(options, "JigsawsOptions");
  const io::CsvTable table = io::read_csv(path, {.expected_columns = 76, .allow_header = false});
  if (table.rows.empty()) throw InputError(path.string(), "no kinematics lines");
  const std::size_t b = 19 * static_cast<std::size_t>(arm);
  ArmRecording out;
  out.dof = 1;
  out.records.reserve(table.rows.size());
  for (std::size_t n = 0; n < table.rows.size(); ++n) {
    const std::vector<double>& row = table.rows[n];
    ArmRecord rec;
    rec.time_s = static_cast<double>(n) / options.rate_hz;
    const Eigen::Vector3d p(row[b], row[b + 1], row[b + 2]);
    Eigen::Matrix3d R;
    R << row[b + 3], row[b + 4], row[b + 5], row[b + 6], row[b + 7], row[b + 8], row[b + 9],
        row[b + 10], row[b + 11];
    rec.pose.linear() = R;
    rec.pose.translation() = options.position_scale * p;
    rec.twist << options.position_scale * Eigen::Vector3d(row[b + 12], row[b + 13], row[b + 14]),
        Eigen::Vector3d(row[b + 15], row[b + 16], row[b + 17]);
    rec.joints.position = Eigen::VectorXd::Constant(1, row[b + 18]);
    rec.joints.velocity = Eigen::VectorXd::Zero(1);
    if (!rec.pose.matrix().allFinite() || !rec.twist.allFinite()) {
      throw InputError(path.string(),
                       detail::concat("line ", n + 1, ": columns ", b + 1, "-", b + 19,
                                      " are not finite after scaling by ", options.position_scale));
    }
    out.records.push_back(std::move(rec));
  }
  return out;
}

bool ReplayArmOptions::is_valid(std::string* why) const {
  if (name.empty()) return invalid(why, "name must not be empty");
  return safety.is_valid(why);
}

ReplayArm::ReplayArm(ArmRecording recording, const ReplayArmOptions& options,
                     std::shared_ptr<const Clock> clock)
    : recording_(std::move(recording)),
      options_(options),
      guard_(options.safety, std::move(clock)) {
  check_options(options_, "ReplayArmOptions");
  check_argument(!recording_.records.empty(), "ReplayArm: the recording is empty");
  for (std::size_t i = 0; i < recording_.records.size(); ++i) {
    const ArmRecord& r = recording_.records[i];
    check_argument(r.joints.position.size() == recording_.dof, "ReplayArm: record ", i, " has ",
                   r.joints.position.size(), " joints, the recording ", recording_.dof);
    check_argument(i == 0 || r.time_s >= recording_.records[i - 1].time_s, "ReplayArm: record ", i,
                   " goes back in time");
  }
  start_ = guard_.now();
}

double ReplayArm::duration_s() const {
  return recording_.records.back().time_s - recording_.records.front().time_s;
}

const ArmRecord& ReplayArm::current(TimePoint* stamp, std::uint64_t* sequence) {
  const double t0 = recording_.records.front().time_s;
  const double elapsed = std::chrono::duration<double>(guard_.now() - start_).count();
  const auto it =
      std::upper_bound(recording_.records.begin(), recording_.records.end(), t0 + elapsed,
                       [](double t, const ArmRecord& r) { return t < r.time_s; });
  const std::size_t i = it == recording_.records.begin()
                            ? 0
                            : static_cast<std::size_t>(it - recording_.records.begin()) - 1;
  const ArmRecord& r = recording_.records[i];
  *stamp = start_ + to_duration(r.time_s - t0);
  *sequence = i + 1;
  guard_.heard_from_device(*stamp);
  return r;
}

template <typename T, typename F>
Sample<T> ReplayArm::read_as(const F& value) {
  const std::scoped_lock lock(mutex_);
  Sample<T> s;
  const ArmRecord& r = current(&s.stamp, &s.sequence);
  s.value = value(r);
  s.status = guard_.classify(s.stamp);
  return s;
}

Sample<JointState> ReplayArm::measured_js() {
  return read_as<JointState>([](const ArmRecord& r) { return r.joints; });
}
Sample<JointState> ReplayArm::setpoint_js() {
  return read_as<JointState>([](const ArmRecord& r) {
    return JointState{r.joints.position, {}, {}};
  });
}
Sample<Eigen::Isometry3d> ReplayArm::measured_cp() {
  return read_as<Eigen::Isometry3d>([](const ArmRecord& r) { return r.pose; });
}
Sample<Eigen::Isometry3d> ReplayArm::setpoint_cp() { return measured_cp(); }
Sample<Vector6d> ReplayArm::measured_cv() {
  return read_as<Vector6d>([](const ArmRecord& r) { return r.twist; });
}
Sample<OperatingState> ReplayArm::operating_state() {
  return read_as<OperatingState>([](const ArmRecord&) {
    return OperatingState{OperatingStateKind::kEnabled, true, false};
  });
}

template <typename F>
CommandStatus ReplayArm::check_command(const F& check) {
  const std::scoped_lock lock(mutex_);
  TimePoint stamp;
  std::uint64_t sequence = 0;
  static_cast<void>(current(&stamp, &sequence));  // the guard hears from the device first
  return check();
}

CommandStatus ReplayArm::servo_jp(const JointCommand& command) {
  return check_command([&] {
    const auto bound = Eigen::VectorXd::Constant(recording_.dof, guard_.options().max_joint_value);
    return guard_.check_joints(command, -bound, bound, Readiness::kReadOnly);
  });
}

CommandStatus ReplayArm::servo_cp(const PoseCommand& command) {
  return check_command([&] { return guard_.check_pose(command, Readiness::kReadOnly); });
}

CommandStatus ReplayArm::servo_cv(const TwistCommand& command) {
  return check_command([&] { return guard_.check_twist(command, Readiness::kReadOnly); });
}

CommandStatus ReplayArm::state_command(StateCommand) {
  const std::scoped_lock lock(mutex_);
  return guard_.refuse(CommandStatus::kUnsupported);
}

CommandCounters ReplayArm::command_counters() const {
  const std::scoped_lock lock(mutex_);
  return guard_.counters();
}

// ---- image folders ------------------------------------------------------------------------------

std::vector<ImagePair> discover_image_pairs(const fs::path& folder) {
  std::vector<ImagePair> pairs;
  for (io::StereoPairFiles& p : io::discover_stereo_pairs(folder))
    pairs.push_back({std::move(p.name), std::move(p.left), std::move(p.right)});
  return pairs;
}

bool ImageFolderOptions::is_valid(std::string* why) const {
  if (name.empty()) return invalid(why, "name must not be empty");
  if (!(std::isfinite(frame_rate_hz) && frame_rate_hz > 0.0))
    return invalid(why, "frame_rate_hz must be finite and > 0");
  return safety.is_valid(why);
}

ImageFolderStereoCamera::ImageFolderStereoCamera(const fs::path& folder,
                                                 const ImageFolderOptions& options,
                                                 std::shared_ptr<const Clock> clock)
    : options_(options), guard_(options.safety, std::move(clock)) {
  check_options(options_, "ImageFolderOptions");
  pairs_ = discover_image_pairs(folder);
  start_ = guard_.now();
}

Sample<StereoImages> ImageFolderStereoCamera::read() {
  const std::scoped_lock lock(mutex_);
  const TimePoint now = guard_.now();
  std::size_t index = 0;
  TimePoint stamp = now;
  if (options_.timing == ReplayTiming::kStepped) {
    if (next_ >= pairs_.size()) {
      guard_.mark_closed();  // end of the folder
      last_.status = ReadStatus::kDisconnected;
      return last_;
    }
    index = next_++;
  } else {
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    index = static_cast<std::size_t>(std::floor(elapsed * options_.frame_rate_hz));
    if (index >= pairs_.size()) {  // past the end: the last pair ages
      last_.status = guard_.classify(last_.stamp);
      return last_;
    }
    stamp = start_ + to_duration(static_cast<double>(index) / options_.frame_rate_hz);
    if (index + 1 == last_.sequence) {  // no new frame yet
      last_.status = guard_.classify(last_.stamp);
      return last_;
    }
    if (index + 1 > last_.sequence + 1) dropped_ += index - last_.sequence;
  }
  const ImagePair& p = pairs_[index];
  Sample<StereoImages> s;
  s.value.left = io::read_image(p.left, options_.mode);
  s.value.right = io::read_image(p.right, options_.mode);
  if (options_.timing == ReplayTiming::kRealTime)
    s.value.source_time_s = static_cast<double>(index) / options_.frame_rate_hz;
  s.stamp = stamp;
  s.sequence = index + 1;
  guard_.heard_from_device(stamp);
  s.status = guard_.classify(stamp);
  last_ = s;
  return s;
}

std::uint64_t ImageFolderStereoCamera::dropped_frames() const {
  const std::scoped_lock lock(mutex_);
  return dropped_;
}

}  // namespace onlinesurg::adapters

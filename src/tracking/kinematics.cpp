#include "onlinesurg/tracking/kinematics.hpp"

#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/json.hpp"

namespace onlinesurg::tracking {
namespace {

namespace fs = std::filesystem;

robot::JointVector segment(const JointReadings::InstrumentVector& q, int first, int n) {
  robot::JointVector out(n);
  for (int i = 0; i < n; ++i) out(i) = q(first + i);
  return out;
}

robot::JointVector to_joint_vector(const JointReadings::CameraVector& q) {
  robot::JointVector out(kCameraJoints);
  for (int i = 0; i < kCameraJoints; ++i) out(i) = q(i);
  return out;
}

bool is_rigid(const Eigen::Isometry3d& T) {
  return T.matrix().allFinite() &&
         (T.linear() * T.linear().transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         T.linear().determinant() > 0.0;
}

// ---- JSON ----------------------------------------------------------------------------------

io::Json transform_json(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d r = rodrigues_from_rotation(T.linear());
  const Eigen::Vector3d t = T.translation();
  return {{"rotation_vector", {r.x(), r.y(), r.z()}}, {"translation_mm", {t.x(), t.y(), t.z()}}};
}

Eigen::Vector3d vector3(const io::Json& object, const std::string& key, const std::string& source) {
  const auto v = io::json_get<std::vector<double>>(object, key, source);
  if (v.size() != 3) {
    throw InputError(source,
                     "field '" + key + "' must have 3 numbers, got " + std::to_string(v.size()));
  }
  const Eigen::Vector3d out(v[0], v[1], v[2]);
  if (!out.allFinite()) throw InputError(source, "field '" + key + "' must be finite");
  return out;
}

double number(const io::Json& object, const std::string& key, const std::string& source) {
  const auto v = io::json_get<double>(object, key, source);
  if (!std::isfinite(v)) throw InputError(source, "field '" + key + "' must be finite");
  return v;
}

Eigen::Isometry3d read_transform(const io::Json& object, const std::string& key,
                                 const std::string& source, bool required) {
  if (!required && (!object.is_object() || !object.contains(key)))
    return Eigen::Isometry3d::Identity();
  const io::Json& T = io::json_at(object, key, source);
  const std::string where = source + ": " + key;
  return make_transform(rotation_from_rodrigues(vector3(T, "rotation_vector", where)),
                        vector3(T, "translation_mm", where));
}

io::Json chain_json(const robot::SerialChain& chain) {
  io::Json dh = io::Json::array();
  for (int i = 0; i < chain.dof(); ++i) {
    const robot::DhJoint& j = chain.joint(i);
    dh.push_back({{"type", j.type == robot::JointType::kRevolute ? "revolute" : "prismatic"},
                  {"a", j.a},
                  {"alpha", j.alpha},
                  {"d", j.d},
                  {"theta", j.theta}});
  }
  return {
      {"dh", dh}, {"base", transform_json(chain.base())}, {"tool", transform_json(chain.tool())}};
}

robot::SerialChain read_chain(const io::Json& root, const std::string& key,
                              const std::string& path) {
  const io::Json& object = io::json_at(root, key, path);
  const std::string source = path + ": " + key;
  const io::Json& dh = io::json_at(object, "dh", source);
  if (!dh.is_array() || dh.size() != static_cast<std::size_t>(kArmJoints)) {
    throw InputError(source,
                     "field 'dh' must be an array of " + std::to_string(kArmJoints) + " joints");
  }
  std::vector<robot::DhJoint> joints;
  for (std::size_t i = 0; i < dh.size(); ++i) {
    const std::string where = source + ".dh[" + std::to_string(i) + "]";
    robot::DhJoint j;
    const auto type = io::json_get_or<std::string>(dh[i], "type", "revolute", where);
    if (type == "revolute") {
      j.type = robot::JointType::kRevolute;
    } else if (type == "prismatic") {
      j.type = robot::JointType::kPrismatic;
    } else {
      throw InputError(where, "field 'type' must be 'revolute' or 'prismatic', got '" + type + "'");
    }
    j.a = number(dh[i], "a", where);
    j.alpha = number(dh[i], "alpha", where);
    j.d = number(dh[i], "d", where);
    j.theta = number(dh[i], "theta", where);
    joints.push_back(j);
  }
  return robot::SerialChain(std::span<const robot::DhJoint>(joints.data(), joints.size()),
                            read_transform(object, "base", source, false),
                            read_transform(object, "tool", source, false));
}

}  // namespace

bool JointReadings::finite() const {
  return std::isfinite(time_s) && instrument.allFinite() && camera.allFinite();
}

HybridKinematics::HybridKinematics(robot::SerialChain instrument_arm,
                                   const robot::InstrumentGeometry& wrist,
                                   robot::SerialChain camera_arm, const Eigen::Isometry3d& T_CB_IB,
                                   camera::PinholeCamera camera)
    : instrument_arm_(std::move(instrument_arm)),
      camera_arm_(std::move(camera_arm)),
      wrist_chain_(robot::endowrist_chain(wrist)),
      wrist_(wrist),
      T_CB_IB_(T_CB_IB),
      camera_(std::move(camera)) {
  check_argument(instrument_arm_.dof() == kArmJoints, "HybridKinematics: the instrument arm needs ",
                 kArmJoints, " joints, got ", instrument_arm_.dof());
  check_argument(camera_arm_.dof() == kCameraJoints, "HybridKinematics: the camera arm needs ",
                 kCameraJoints, " joints, got ", camera_arm_.dof());
  check_argument(is_rigid(T_CB_IB_),
                 "HybridKinematics: the base-to-base transform must be a finite rigid transform");
}

HybridKinematics HybridKinematics::with_base_to_base(const Eigen::Isometry3d& T_CB_IB) const {
  return HybridKinematics(instrument_arm_, wrist_, camera_arm_, T_CB_IB, camera_);
}

Eigen::Isometry3d HybridKinematics::camera_pose(const JointReadings& q) const {
  return camera_arm_.forward_kinematics(to_joint_vector(q.camera));
}

Eigen::Isometry3d HybridKinematics::instrument_base_in_camera(const JointReadings& q) const {
  return camera_pose(q).inverse() * T_CB_IB_;
}

std::optional<InstrumentPose> HybridKinematics::instrument_in_camera(const JointReadings& q) const {
  if (!q.instrument.allFinite() || !q.camera.allFinite()) return std::nullopt;
  InstrumentPose out;
  // (3.3): ᶜT_M = (ᶜᴮT_C)⁻¹ · ᶜᴮT_IB · ᴵᴮT_M(q_e1..6).
  out.T_C_M = instrument_base_in_camera(q) *
              instrument_arm_.forward_kinematics(segment(q.instrument, 0, kArmJoints));
  const double roll = q.instrument(6), pitch = q.instrument(7);
  const double jaw1 = q.instrument(8), jaw2 = q.instrument(9);
  robot::JointVector w(3);
  w << roll, pitch, 0.5 * (jaw1 + jaw2);
  const Eigen::Isometry3d F1 = wrist_chain_.frame(w, 1);  // E with x = −y_E, z = x_E
  out.T_C_E = out.T_C_M * F1;
  // DH frame 1 → E: x_E = z_1, y_E = −x_1, z_E = −y_1.
  Eigen::Matrix3d R_1_E;
  R_1_E << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  out.T_C_E.linear() = out.T_C_E.linear() * R_1_E;
  const Eigen::Isometry3d F3 = out.T_C_M * wrist_chain_.frame(w, 3);  // x = mean jaw direction
  out.T_C_W = F3;
  auto jaw_tip = [&](double yaw) {
    robot::JointVector qj(3);
    qj << roll, pitch, yaw;
    return Eigen::Vector3d(out.T_C_M * wrist_chain_.frame(qj, 3) *
                           Eigen::Vector3d(wrist_.jaw_length_mm, 0, 0));
  };
  out.jaw_tip_1 = jaw_tip(jaw1);
  out.jaw_tip_2 = jaw_tip(jaw2);
  out.clasper_rad = std::abs(jaw1 - jaw2);
  out.axis.distal_end_mm = out.T_C_E.translation();
  out.axis.direction = -out.T_C_E.linear().col(2);  // towards the trocar
  out.axis.radius_mm = wrist_.shaft_radius_mm;
  out.axis.model_length_mm = wrist_.model_length_mm;
  out.axis.tip_mm = F3 * Eigen::Vector3d(0.5 * wrist_.jaw_length_mm, 0, 0);
  return out;
}

std::optional<KinematicPrediction> HybridKinematics::predict(const JointReadings& q) const {
  if (!q.finite()) return std::nullopt;
  const auto pose = instrument_in_camera(q);
  if (!pose) return std::nullopt;
  return project_axis(pose->axis, camera_, q.time_s);  // (3.4)-(3.5)
}

// ---- files ---------------------------------------------------------------------------------

HybridKinematics read_robot_description(const fs::path& path) {
  const io::Json root = io::read_json(path);
  const std::string p = path.string();
  robot::SerialChain instrument = read_chain(root, "instrument_arm", p);
  robot::SerialChain camera_arm = read_chain(root, "camera_arm", p);
  const io::Json& wj = io::json_at(root, "endowrist", p);
  const std::string ws = p + ": endowrist";
  robot::InstrumentGeometry wrist;
  wrist.shaft_length_mm = number(wj, "shaft_length_mm", ws);
  wrist.shaft_radius_mm = number(wj, "shaft_radius_mm", ws);
  wrist.wrist_length_mm = number(wj, "wrist_length_mm", ws);
  wrist.jaw_length_mm = number(wj, "jaw_length_mm", ws);
  wrist.model_length_mm = number(wj, "model_length_mm", ws);
  if (std::string why; !wrist.is_valid(&why)) throw InputError(ws, why);
  const Eigen::Isometry3d T_CB_IB = read_transform(root, "base_to_base", p, true);
  const io::Json& cj = io::json_at(root, "camera", p);
  const std::string cs = p + ": camera";
  const int width = io::json_get<int>(cj, "width", cs),
            height = io::json_get<int>(cj, "height", cs);
  camera::Intrinsics K{number(cj, "fx", cs), number(cj, "fy", cs), number(cj, "cx", cs),
                       number(cj, "cy", cs), 0.0};
  camera::Distortion D;
  if (cj.contains("distortion")) {
    const auto d = io::json_get<std::vector<double>>(cj, "distortion", cs);
    if (d.size() != 5)
      throw InputError(cs, "field 'distortion' must have 5 numbers [k1, k2, p1, p2, k3]");
    D = camera::Distortion::from_coefficients({d[0], d[1], d[2], d[3], d[4]});
  }
  if (!is_rigid(T_CB_IB)) throw InputError(p, "field 'base_to_base' is not a rigid transform");
  std::optional<camera::PinholeCamera> cam;
  try {
    cam.emplace(width, height, K, D);
  } catch (const InvalidArgument& e) {
    throw InputError(cs, e.what());
  }
  return HybridKinematics(std::move(instrument), wrist, std::move(camera_arm), T_CB_IB, *cam);
}

void write_robot_description(const fs::path& path, const HybridKinematics& robot) {
  const camera::PinholeCamera& c = robot.camera();
  const auto d = c.distortion().coefficients();
  const robot::InstrumentGeometry& w = robot.wrist();
  const io::Json root = {{"instrument_arm", chain_json(robot.instrument_arm())},
                         {"endowrist",
                          {{"shaft_length_mm", w.shaft_length_mm},
                           {"shaft_radius_mm", w.shaft_radius_mm},
                           {"wrist_length_mm", w.wrist_length_mm},
                           {"jaw_length_mm", w.jaw_length_mm},
                           {"model_length_mm", w.model_length_mm}}},
                         {"camera_arm", chain_json(robot.camera_arm())},
                         {"base_to_base", transform_json(robot.base_to_base())},
                         {"camera",
                          {{"width", c.width()},
                           {"height", c.height()},
                           {"fx", c.intrinsics().fx},
                           {"fy", c.intrinsics().fy},
                           {"cx", c.intrinsics().cx},
                           {"cy", c.intrinsics().cy},
                           {"distortion", {d[0], d[1], d[2], d[3], d[4]}}}}};
  io::write_json(path, root);
}

const std::vector<std::string>& joint_csv_header() {
  static const std::vector<std::string> header = [] {
    std::vector<std::string> h = {"time_s"};
    for (int i = 1; i <= kInstrumentJoints; ++i) h.push_back("e" + std::to_string(i));
    for (int i = 1; i <= kCameraJoints; ++i) h.push_back("c" + std::to_string(i));
    return h;
  }();
  return header;
}

/// Bound of every value of a joint CSV: times in s, joints in rad or mm (1e6 mm = 1 km).
constexpr double kMaxJointCsvValue = 1e6;

std::vector<JointReadings> read_joint_csv(const fs::path& path) {
  const io::CsvTable table = io::read_csv(
      path, {.expected_columns = kJointColumns, .allow_header = true, .allow_non_finite = true});
  std::vector<JointReadings> out;
  out.reserve(table.rows.size());
  for (std::size_t n = 0; n < table.rows.size(); ++n) {
    const auto& r = table.rows[n];
    for (std::size_t c = 0; c < r.size(); ++c) {
      // NaN marks a missing reading; ±Inf or 1e308 is no joint position (rad or mm).
      if (std::isinf(r[c]) || std::abs(r[c]) > kMaxJointCsvValue) {
        throw InputError(path.string(), detail::concat("data row ", n + 1, ", column ", c + 1, ": ",
                                                       r[c], " is outside [-", kMaxJointCsvValue,
                                                       ", ", kMaxJointCsvValue, "]"));
      }
    }
    JointReadings q;
    q.time_s = r[0];
    for (int i = 0; i < kInstrumentJoints; ++i)
      q.instrument(i) = r[static_cast<std::size_t>(1 + i)];
    for (int i = 0; i < kCameraJoints; ++i)
      q.camera(i) = r[static_cast<std::size_t>(1 + kInstrumentJoints + i)];
    out.push_back(q);
  }
  return out;
}

void write_joint_csv(const fs::path& path, const std::vector<JointReadings>& rows) {
  io::CsvTable table;
  table.header = joint_csv_header();
  for (const auto& q : rows) {
    std::vector<double> r = {q.time_s};
    for (int i = 0; i < kInstrumentJoints; ++i) r.push_back(q.instrument(i));
    for (int i = 0; i < kCameraJoints; ++i) r.push_back(q.camera(i));
    table.rows.push_back(std::move(r));
  }
  io::write_csv(path, table);
}

Eigen::Isometry3d calibration_error(double rotation_deg, double translation_mm) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Eigen::Vector3d shift = Eigen::Vector3d(0.6, 0.7, -0.39).normalized();
  return make_transform(
      Eigen::AngleAxisd(rotation_deg * std::numbers::pi / 180.0, axis).toRotationMatrix(),
      translation_mm * shift);
}

}  // namespace onlinesurg::tracking

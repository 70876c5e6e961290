#include "onlinesurg/adapters/dds/laparoscope.hpp"

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <numbers>
#include <stop_token>
#include <thread>

#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/robot/arm.hpp"
#include "onlinesurg/robot/trocar.hpp"

namespace onlinesurg::adapters_dds {
namespace {

constexpr int kJoints = tracking::kArmJoints;

bool six_finite(const Eigen::VectorXd& q) { return q.size() == kJoints && q.allFinite(); }

Eigen::Isometry3d along_z(double mm) {
  return make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, mm));
}

Eigen::Isometry3d along_x(double mm) {
  return make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(mm, 0.0, 0.0));
}

const LaparoscopeRigOptions& checked(const LaparoscopeRigOptions& o) {
  check_options(o, "LaparoscopeRigOptions");
  return o;
}

/// The needle driver's mount at the home joints, in the home camera frame: the shaft through
/// the trocar, its distal end at the motion's centre (robot::rcm_frame_towards: z into the
/// patient).
Eigen::Isometry3d home_mount(const sim::LaparoscopeSequenceOptions& r) {
  const Eigen::Vector3d& trocar = r.motion.trocar_mm;
  const Eigen::Vector3d& end = r.motion.centre_mm;
  return robot::rcm_frame_towards(trocar, end) *
         along_z((end - trocar).norm() - r.instrument.shaft_length_mm);
}

tracking::HybridKinematics make_robot(const LaparoscopeRigOptions& o,
                                      const camera::PinholeCamera& lens) {
  robot::SerialChain arm = robot::six_axis_arm(along_z(o.flange_to_mount_mm));
  robot::SerialChain camera_arm = robot::six_axis_arm(along_z(o.flange_to_camera_mm));
  const Eigen::Isometry3d T_CB_C = camera_arm.forward_kinematics(o.camera_home);
  const Eigen::Isometry3d T_C_IB =
      home_mount(o.render) * arm.forward_kinematics(o.arm_home).inverse();
  camera::PinholeCamera ideal(lens.width(), lens.height(), lens.intrinsics(), camera::Distortion{});
  return tracking::HybridKinematics(std::move(arm), o.render.instrument, std::move(camera_arm),
                                    T_CB_C * T_C_IB, std::move(ideal));
}

/// The believed robot: the true base-to-base transform with the options' calibration error.
tracking::HybridKinematics believed(const tracking::HybridKinematics& truth,
                                    const LaparoscopeRigOptions& o) {
  return truth.with_base_to_base(truth.base_to_base() *
                                 tracking::calibration_error(o.prediction_rotation_error_deg,
                                                             o.prediction_translation_error_mm));
}

}  // namespace

bool LaparoscopeRigOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!render.is_valid(&inner)) return invalid(why, "render: " + inner);
  if (!six_finite(arm_home) || !six_finite(camera_home))
    return invalid(why, "arm_home and camera_home must have 6 finite joints");
  if (!(flange_to_mount_mm >= 0.0 && flange_to_mount_mm <= 1000.0) ||
      !(flange_to_camera_mm >= 0.0 && flange_to_camera_mm <= 1000.0))
    return invalid(why, "flange_to_mount_mm and flange_to_camera_mm must be in [0, 1000]");
  if (!(std::abs(roll_rad) <= std::numbers::pi)) return invalid(why, "roll_rad must be in ±π");
  if (!(std::abs(wrist_pitch_rad) <= 1.5)) return invalid(why, "wrist_pitch_rad must be in ±1.5");
  if (!(clasper_rad >= 0.0 && clasper_rad <= 1.5))
    return invalid(why, "clasper_rad must be in [0, 1.5]");
  if (!(prediction_rotation_error_deg >= 0.0 && prediction_rotation_error_deg < 90.0))
    return invalid(why, "prediction_rotation_error_deg must be in [0, 90)");
  if (!(prediction_translation_error_mm >= 0.0 && prediction_translation_error_mm < 1000.0))
    return invalid(why, "prediction_translation_error_mm must be in [0, 1000)");
  if (!(stereo_baseline_mm > 0.0 && stereo_baseline_mm <= 50.0))
    return invalid(why, "stereo_baseline_mm must be in (0, 50]");
  return true;
}

LaparoscopeRig::LaparoscopeRig(const LaparoscopeRigOptions& options)
    : options_(checked(options)),
      scene_(std::make_shared<const sim::LaparoscopeSequence>(options.render)),
      true_robot_(make_robot(options, scene_->camera())),
      robot_(believed(true_robot_, options)),
      T_W_CB_(true_robot_.camera_arm().forward_kinematics(options.camera_home).inverse()) {}

tracking::JointReadings LaparoscopeRig::readings(const Eigen::VectorXd& arm_q,
                                                 const Eigen::VectorXd& camera_q,
                                                 double time_s) const {
  check_argument(arm_q.size() == kJoints && camera_q.size() == kJoints,
                 "LaparoscopeRig: both arms need ", kJoints, " joints, got ", arm_q.size(), " and ",
                 camera_q.size());
  tracking::JointReadings q;
  q.time_s = time_s;
  q.instrument.head<kJoints>() = arm_q;
  q.instrument.tail<tracking::kWristJoints>() << options_.roll_rad, options_.wrist_pitch_rad,
      0.5 * options_.clasper_rad, -0.5 * options_.clasper_rad;
  q.camera = camera_q;
  return q;
}

sim::LaparoscopeFrame LaparoscopeRig::render(const Eigen::VectorXd& arm_q,
                                             const Eigen::VectorXd& camera_q, double time_s) const {
  return render_eye(arm_q, camera_q, time_s, Eigen::Isometry3d::Identity());
}

sim::LaparoscopeFrame LaparoscopeRig::render_right(const Eigen::VectorXd& arm_q,
                                                   const Eigen::VectorXd& camera_q,
                                                   double time_s) const {
  return render_eye(arm_q, camera_q, time_s, along_x(options_.stereo_baseline_mm));
}

camera::StereoRig LaparoscopeRig::stereo_rig() const {
  camera::StereoRig rig{lens(), lens()};
  rig.T_right_left = along_x(options_.stereo_baseline_mm).inverse();
  return rig;
}

sim::LaparoscopeFrame LaparoscopeRig::render_eye(const Eigen::VectorXd& arm_q,
                                                 const Eigen::VectorXd& camera_q, double time_s,
                                                 const Eigen::Isometry3d& T_C_eye) const {
  const tracking::JointReadings q = readings(arm_q, camera_q, time_s);
  const std::optional<tracking::InstrumentPose> pose = true_robot_.instrument_in_camera(q);
  check_argument(pose.has_value(), "LaparoscopeRig::render: the joints must be finite");
  // (3.3) gives the mount in the camera; the renderer takes it in W (the camera at home).
  sim::LaparoscopeView view;
  view.time_s = time_s;
  const Eigen::Isometry3d T_W_C = T_W_CB_ * true_robot_.camera_pose(q);
  view.T_W_C = T_W_C * T_C_eye;
  view.posture.T_C_M = T_W_C * pose->T_C_M;
  view.posture.roll_rad = q.instrument(6);
  view.posture.pitch_rad = q.instrument(7);
  view.posture.jaw1_rad = q.instrument(8);
  view.posture.jaw2_rad = q.instrument(9);
  return scene_->render_view(view);
}

// ---- LaparoscopeServer ----------------------------------------------------------------------

bool LaparoscopeServerOptions::is_valid(std::string* why) const {
  try {
    (void)dds_topic_name(image_topic);
  } catch (const InvalidArgument& e) {
    return invalid(why, std::string("image_topic: ") + e.what());
  }
  if (!right_image_topic.empty()) {
    try {
      (void)dds_topic_name(right_image_topic);
    } catch (const InvalidArgument& e) {
      return invalid(why, std::string("right_image_topic: ") + e.what());
    }
    if (right_image_topic == image_topic)
      return invalid(why, "right_image_topic must differ from image_topic");
  }
  if (!(rate_hz > 0.0 && rate_hz <= 100.0)) return invalid(why, "rate_hz must be in (0, 100]");
  return true;
}

struct LaparoscopeServer::Impl {
  std::shared_ptr<const LaparoscopeRig> rig;
  std::shared_ptr<adapters::ArmInterface> instrument, camera;
  LaparoscopeServerOptions options;
  std::unique_ptr<Publisher<Image>> publisher, right_publisher;
  Image message, right_message;
  std::atomic<std::uint64_t> published{0}, right_published{0}, skipped{0};
  std::atomic<double> render_seconds{0.0};
  std::jthread thread;  // last: stopped and joined first

  void publish_frame(adapters::TimePoint start) {
    const adapters::Sample<adapters::JointState> q_arm = instrument->measured_js();
    const adapters::Sample<adapters::JointState> q_camera = camera->measured_js();
    // A reading that is not kOk, or not six finite joints, is not drawn (render would refuse it).
    if (!q_arm.ok() || !q_camera.ok() || !six_finite(q_arm.value.position) ||
        !six_finite(q_camera.value.position)) {
      ++skipped;
      return;
    }
    const double t = std::max(0.0, std::chrono::duration<double>(q_arm.stamp - start).count());
    const sim::LaparoscopeFrame frame =
        rig->render(q_arm.value.position, q_camera.value.position, t);
    render_seconds.store(render_seconds.load() + frame.seconds);
    message.header.stamp = ros_time(q_arm.stamp, ClockPair::now());
    message.image = frame.image;
    if (publisher->publish(message)) ++published;
    if (!right_publisher) return;
    const sim::LaparoscopeFrame right =
        rig->render_right(q_arm.value.position, q_camera.value.position, t);
    render_seconds.store(render_seconds.load() + right.seconds);
    right_message.header.stamp = message.header.stamp;  // one instant: a synchronised pair
    right_message.image = right.image;
    if (right_publisher->publish(right_message)) ++right_published;
  }

  void run(const std::stop_token& stop) {
    const auto period = std::chrono::duration_cast<adapters::Duration>(
        std::chrono::duration<double>(1.0 / options.rate_hz));
    std::mutex m;
    std::condition_variable_any cv;
    const auto start = adapters::SteadyClock::now();
    auto next = start;
    while (!stop.stop_requested()) {
      publish_frame(start);
      next += period;
      const auto now = adapters::SteadyClock::now();
      if (next < now) next = now;  // a slow render: no burst to catch up
      std::unique_lock lock(m);
      cv.wait_until(lock, stop, next, [] { return false; });
    }
  }
};

LaparoscopeServer::LaparoscopeServer(const Participant& participant,
                                     std::shared_ptr<const LaparoscopeRig> rig,
                                     std::shared_ptr<adapters::ArmInterface> instrument,
                                     std::shared_ptr<adapters::ArmInterface> camera,
                                     const LaparoscopeServerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_options(options, "LaparoscopeServerOptions");
  check_argument(rig != nullptr && instrument != nullptr && camera != nullptr,
                 "LaparoscopeServer: the rig and both arms are required");
  check_argument(instrument->dof() == kJoints && camera->dof() == kJoints,
                 "LaparoscopeServer: both arms need ", kJoints, " joints, got ", instrument->dof(),
                 " and ", camera->dof());
  Impl& s = *impl_;
  s.rig = std::move(rig);
  s.instrument = std::move(instrument);
  s.camera = std::move(camera);
  s.options = options;
  s.message.header.frame_id = options.frame_id;
  s.message.encoding = PixelEncoding::kBgr8;
  s.publisher = std::make_unique<Publisher<Image>>(participant, options.image_topic);
  if (!options.right_image_topic.empty()) {
    s.right_message.header.frame_id = options.frame_id + "_right";
    s.right_message.encoding = PixelEncoding::kBgr8;
    s.right_publisher = std::make_unique<Publisher<Image>>(participant, options.right_image_topic);
  }
  s.thread = std::jthread([&s](const std::stop_token& stop) { s.run(stop); });
}

LaparoscopeServer::~LaparoscopeServer() { stop(); }

void LaparoscopeServer::stop() {
  if (impl_->thread.joinable()) {
    impl_->thread.request_stop();
    impl_->thread.join();
  }
}

LaparoscopeServerStats LaparoscopeServer::stats() const {
  return {impl_->published.load(), impl_->right_published.load(), impl_->skipped.load(),
          impl_->render_seconds.load()};
}

}  // namespace onlinesurg::adapters_dds

#pragma once
/// The simulated laparoscope of the robot server and the robot description of the tracking node
/// (issue 12, "Processes"): one rig, built the same way in both processes, so that the frames
/// `node robot --laparoscope` renders from its arms' joints are the frames whose kinematic
/// prediction `node track` computes from the same joints (dissertation Sec. 3.2.2, (3.1)–(3.5)).
///
/// The rig is a tracking::HybridKinematics: a six-axis instrument arm (robot::six_axis_arm, flange
/// → instrument mount `flange_to_mount_mm` along the flange's z) carrying the needle driver of the
/// render options, a six-axis camera arm (flange → optical centre `flange_to_camera_mm`), and the
/// base-to-base transform that puts the instrument's shaft, at the arms' home joints, through the
/// render options' trocar with its distal end at the motion's centre (where the tissue is in
/// view). The wrist joints, which the served six-axis arm lacks, are held (as the program holds
/// them, program::FollowOptions). The rig's camera is the ideal one (the tracker works on
/// undistorted frames); `lens()` is the rendered camera with its distortion.
///
/// World frame W of the renderer: the laparoscope's optical centre at the camera arm's home
/// joints (the tissue lies in front of it, sim::LaparoscopeView).
///
/// Thread safety: a rig is immutable after construction; render() is const and reentrant.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "onlinesurg/adapters/dds/transport.hpp"
#include "onlinesurg/adapters/interfaces.hpp"
#include "onlinesurg/camera/stereo_rig.hpp"
#include "onlinesurg/sim/laparoscope_sequence.hpp"
#include "onlinesurg/tracking/kinematics.hpp"

namespace onlinesurg::adapters_dds {

struct LaparoscopeRigOptions {
  /// default: PAL 720×576 with the sequence's wide-angle lens, 1 ray per pixel, one render
  /// thread (a server shares its machine with a 1 kHz loop); `frames` and the scripted effects
  /// are not used (each view is posed from the joints)
  sim::LaparoscopeSequenceOptions render = [] {
    sim::LaparoscopeSequenceOptions o;
    o.frames = 1;
    o.samples_per_side = 1;
    o.threads = 1;
    o.effects.occlusion = false;
    return o;
  }();
  /// default (0, −0.6, 0.5, 0, 0.6, 0) (away from the arm's singularities); the instrument arm's
  /// home joints, rad, 6 finite values
  Eigen::VectorXd arm_home = (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();
  /// default the same; the camera arm's home joints, rad, 6 finite values
  Eigen::VectorXd camera_home = (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();
  double flange_to_mount_mm = 80.0;    ///< default 80; instrument flange → mount, mm, [0, 1000]
  double flange_to_camera_mm = 380.0;  ///< default 380; camera flange → optical centre, mm
  double roll_rad = 0.0;               ///< default 0; the held instrument roll, rad, |·| ≤ π
  double wrist_pitch_rad = 0.2;        ///< default 0.2; the held wrist pitch, rad, |·| ≤ 1.5
  double clasper_rad = 0.3;            ///< default 0.3; the held jaw opening, rad, [0, 1.5]
  /// default 0°, 0 mm: the error of the base-to-base calibration robot() believes (a rotation
  /// about a fixed oblique axis, a shift along a fixed oblique direction, applied on the
  /// instrument base's side); the frames are always rendered with the true one. ≥ 0, < 90° and
  /// < 1000 mm
  double prediction_rotation_error_deg = 0.0;
  double prediction_translation_error_mm = 0.0;
  /// default 5 mm (a 12 mm stereo endoscope's); the right eye's optical centre on the left
  /// camera's x axis, same orientation and lens (a rectified pair but for the lens distortion),
  /// mm, (0, 50]
  double stereo_baseline_mm = 5.0;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

class LaparoscopeRig {
 public:
  /// Builds the renderer (lens inversion over the image: tens of ms) and the robots. Throws
  /// InvalidArgument for invalid options.
  explicit LaparoscopeRig(const LaparoscopeRigOptions& options = {});

  [[nodiscard]] const LaparoscopeRigOptions& options() const noexcept { return options_; }
  /// Both arms, the wrist, the believed base-to-base transform and the ideal camera: what the
  /// tracker predicts with.
  [[nodiscard]] const tracking::HybridKinematics& robot() const noexcept { return robot_; }
  /// The same with the true base-to-base transform: what the frames show.
  [[nodiscard]] const tracking::HybridKinematics& true_robot() const noexcept {
    return true_robot_;
  }
  /// The rendered camera, with its lens distortion.
  [[nodiscard]] const camera::PinholeCamera& lens() const noexcept { return scene_->camera(); }
  /// q = [q_e, q_c] of (3.1)–(3.2) for the arms' six joints each (rad), the wrist held, at
  /// `time_s`. Throws InvalidArgument unless both vectors have 6 entries.
  [[nodiscard]] tracking::JointReadings readings(const Eigen::VectorXd& arm_q,
                                                 const Eigen::VectorXd& camera_q,
                                                 double time_s) const;
  /// The laparoscope's view of the instrument at these joints (sim::LaparoscopeSequence::
  /// render_view; `time_s` ≥ 0 selects the sensor noise). The truth is in the camera's frame.
  /// Throws InvalidArgument for non-finite joints or a negative time.
  [[nodiscard]] sim::LaparoscopeFrame render(const Eigen::VectorXd& arm_q,
                                             const Eigen::VectorXd& camera_q, double time_s) const;
  /// The right eye's view at these joints (stereo_baseline_mm to the right of the left eye that
  /// render() draws; the same sensor noise). The truth is in the right camera's frame.
  [[nodiscard]] sim::LaparoscopeFrame render_right(const Eigen::VectorXd& arm_q,
                                                   const Eigen::VectorXd& camera_q,
                                                   double time_s) const;
  /// The stereo laparoscope: both eyes with lens(), T_right_left a shift of −baseline along x
  /// (mm). Rectified once each image's lens distortion is removed.
  [[nodiscard]] camera::StereoRig stereo_rig() const;

 private:
  LaparoscopeRigOptions options_;
  std::shared_ptr<const sim::LaparoscopeSequence> scene_;
  tracking::HybridKinematics true_robot_;
  tracking::HybridKinematics robot_;
  Eigen::Isometry3d T_W_CB_ = Eigen::Isometry3d::Identity();  ///< W = camera at home

  /// The view of the eye at `T_C_eye` from the left camera C.
  [[nodiscard]] sim::LaparoscopeFrame render_eye(const Eigen::VectorXd& arm_q,
                                                 const Eigen::VectorXd& camera_q, double time_s,
                                                 const Eigen::Isometry3d& T_C_eye) const;
};

struct LaparoscopeServerOptions {
  /// default "/ECM/left/image_raw"; ROS 2 topic of the rendered frames (sensor_msgs/Image, bgr8,
  /// sensor-data QoS)
  std::string image_topic = "/ECM/left/image_raw";
  /// default 10; frames per second, Hz, (0, 100]. A frame that takes longer to render than the
  /// period delays the next one (no burst to catch up)
  double rate_hz = 10.0;
  std::string frame_id = "ECM";  ///< default "ECM"; header.frame_id of the frames
  /// default empty: no right eye; else the ROS 2 topic of the right eye's frames (rendered after
  /// the left one, same stamp, header.frame_id `frame_id` + "_right"), e.g.
  /// "/ECM/right/image_raw"
  std::string right_image_topic;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What the server did (snapshots of atomic counters).
struct LaparoscopeServerStats {
  std::uint64_t published = 0;        ///< frames rendered and published (left eye)
  std::uint64_t right_published = 0;  ///< right eye's frames published
  std::uint64_t skipped = 0;          ///< ticks with a reading not kOk or not six finite joints
  double render_seconds = 0.0;        ///< wall time spent rendering, s
};

/// Renders the laparoscope's view from the two arms' measured_js at a rate and publishes it,
/// stamped with the instrument arm's reading (the instant the frame shows). Rendering runs on the
/// server's own thread.
class LaparoscopeServer {
 public:
  /// Throws InvalidArgument for invalid options, null devices or arms that do not have six
  /// joints, IoError when Cyclone cannot create the writer.
  LaparoscopeServer(const Participant& participant, std::shared_ptr<const LaparoscopeRig> rig,
                    std::shared_ptr<adapters::ArmInterface> instrument,
                    std::shared_ptr<adapters::ArmInterface> camera,
                    const LaparoscopeServerOptions& options = {});
  /// Stops the thread (waits for a frame being rendered).
  ~LaparoscopeServer();
  LaparoscopeServer(const LaparoscopeServer&) = delete;
  LaparoscopeServer& operator=(const LaparoscopeServer&) = delete;

  /// Stops publishing (idempotent); the counts stay readable.
  void stop();
  [[nodiscard]] LaparoscopeServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace onlinesurg::adapters_dds

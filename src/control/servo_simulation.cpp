#include "onlinesurg/control/servo_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/robot/trocar.hpp"

namespace onlinesurg::control {

bool ServoSimulationOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!servo.is_valid(&inner)) return invalid(why, "servo: " + inner);
  if (!predictor.is_valid(&inner)) return invalid(why, "predictor: " + inner);
  if (iterations < 1)
    return invalid(why, detail::concat("iterations must be >= 1, got ", iterations));
  if (!(vision_rate_hz > 0.0 && std::isfinite(vision_rate_hz)))
    return invalid(why, "vision_rate_hz must be > 0");
  if (!(robot_rate_hz >= vision_rate_hz && std::isfinite(robot_rate_hz))) {
    return invalid(why, "robot_rate_hz must be >= vision_rate_hz");
  }
  if (!(focal_px > 0.0)) return invalid(why, "focal_px must be > 0");
  if (width < 2 || height < 2) return invalid(why, "width and height must be >= 2");
  if (!(baseline > 0.0)) return invalid(why, "baseline must be > 0");
  if (!(feature_noise_px >= 0.0)) return invalid(why, "feature_noise_px must be >= 0");
  if (!(instrument_start.allFinite() && target.allFinite() && instrument_trocar.allFinite() &&
        kinematic_bias.allFinite() && camera_feature_point.allFinite() &&
        camera_pivots.allFinite())) {
    return invalid(why, "positions must be finite");
  }
  if (!(instrument_start.z() > 0.0 && target.z() > 0.0))
    return invalid(why, "start and target must be in front of the camera");
  if (!(camera_depth > servo.min_depth))
    return invalid(why, "camera_depth must be > servo.min_depth");
  return true;
}

namespace {

/// The laparoscope of the simulation: an ideal (distortion free) pinhole with the principal point
/// at the image centre. Features are normalised coordinates K⁻¹·pixel (camera::PinholeCamera::
/// pixel_to_distorted, equal to the undistorted ones without distortion).
camera::PinholeCamera laparoscope(const ServoSimulationOptions& o) {
  return camera::PinholeCamera(
      o.width, o.height,
      {.fx = o.focal_px, .fy = o.focal_px, .cx = 0.5 * (o.width - 1), .cy = 0.5 * (o.height - 1)});
}

Eigen::Vector2d project(const Eigen::Vector3d& p) { return {p.x() / p.z(), p.y() / p.z()}; }

/// The servo gains with the simulated laparoscope's focal length.
ServoOptions servo_options(const ServoSimulationOptions& o) {
  ServoOptions so = o.servo;
  so.focal_px = o.focal_px;
  return so;
}

/// Robot steps per vision frame: robot_rate_hz / vision_rate_hz rounded, at least 1.
int substeps_per_frame(const ServoSimulationOptions& o) {
  return std::max(1, static_cast<int>(std::lround(o.robot_rate_hz / o.vision_rate_hz)));
}

/// The predictor's measurement variance is at least the simulated tracking noise (normalised).
PredictorOptions predictor_options(const ServoSimulationOptions& o) {
  PredictorOptions p = o.predictor;
  const double sigma = o.feature_noise_px / o.focal_px;
  p.measurement_noise = std::max(p.measurement_noise, sigma * sigma);
  return p;
}

void finish_summary(ServoSimulationResult& result) {
  for (std::size_t k = 0; k < result.samples.size(); ++k) {
    const ServoSample& s = result.samples[k];
    result.max_rcm_distance = std::max(result.max_rcm_distance, s.rcm_distance);
    result.max_twist_residual = std::max(result.max_twist_residual, s.twist_residual);
    if (result.iterations_to_1px < 0 && s.image_based && s.error_px < 1.0)
      result.iterations_to_1px = static_cast<int>(k);
    if (result.switch_iteration < 0 && s.image_based) result.switch_iteration = static_cast<int>(k);
  }
  result.final_error_px = result.samples.back().error_px;
  result.status = result.iterations_to_1px >= 0 && result.final_error_px < 1.0
                      ? ServoSimulationStatus::kConverged
                      : ServoSimulationStatus::kMaxIterations;
}

/// Moves the joints along the command's twist for dt through the tool Jacobian (4.26), within the
/// joint limits; `record` (the frame's first substep) gets the twist, status and twist residual.
void apply_twist(const robot::SerialChain& chain, const ServoCommand& command, double dt,
                 robot::JointVector& q, ServoSample* record) {
  const robot::Jacobian J = chain.jacobian_tool(q);
  const robot::JointVector qdot = robot::joint_rates(J, command.twist);
  if (record != nullptr) {
    record->twist = command.twist;
    record->status = command.status;
    record->twist_residual = (J * qdot - command.twist).norm();
  }
  q = chain.clamp(q + qdot * dt);
}

/// Both tracked tip pixels in front of the cameras and inside the images, 5 px from the border.
bool visible_in_both(const ServoSimulationOptions& o, const Eigen::Vector3d& p_left,
                     const Eigen::Vector3d& p_right, const ServoSample& sample) {
  const double margin = 5.0;
  return p_left.z() > 0 && p_right.z() > 0 && sample.pixel_left.x() > margin &&
         sample.pixel_left.y() > margin && sample.pixel_left.x() < o.width - margin &&
         sample.pixel_left.y() < o.height - margin && sample.pixel_right.x() > margin &&
         sample.pixel_right.y() > margin && sample.pixel_right.x() < o.width - margin &&
         sample.pixel_right.y() < o.height - margin;
}

/// The instrument task's fixed set-up: servo, RCM chain, stereo laparoscope and goal features.
struct InstrumentTask {
  const ServoSimulationOptions& o;
  InstrumentServo servo;
  camera::PinholeCamera cam;
  Eigen::Isometry3d T_right_left;
  robot::SerialChain chain;  ///< world = left camera frame (the laparoscope is still)
  Eigen::Vector4d s_goal;    ///< normalised goal features [left; right]
  int substeps;              ///< robot steps per vision frame
  double dt;                 ///< robot step, s

  explicit InstrumentTask(const ServoSimulationOptions& options)
      : o(options),
        servo(servo_options(options)),
        cam(laparoscope(options)),
        T_right_left(
            make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-options.baseline, 0, 0))),
        chain(robot::make_rcm_instrument(
            robot::rcm_frame_towards(options.instrument_trocar, options.instrument_start))),
        s_goal(project(options.target).x(), project(options.target).y(),
               project(T_right_left * options.target).x(),
               project(T_right_left * options.target).y()),
        substeps(substeps_per_frame(options)),
        dt(1.0 / (options.vision_rate_hz * substeps)) {}

  /// The robot-rate steps of one vision frame: image-based on the (predicted) stereo features once
  /// the tip has been seen, position-based on the biased kinematic estimate before (4.3).
  void run_substeps(const Eigen::Vector4d& measured, bool image_based,
                    FeaturePredictor<4>& predictor, robot::JointVector& q,
                    ServoSample& sample) const {
    for (int sub = 0; sub < substeps; ++sub) {
      const Eigen::Isometry3d Ts = chain.forward_kinematics(q);
      const Eigen::Matrix3d R_E_left = Ts.linear().transpose();
      const double depth = robot::insertion_depth(Ts, o.instrument_trocar);
      ServoCommand command;
      if (image_based) {
        const Eigen::Vector4d s =
            o.use_predictor ? Eigen::Vector4d(predictor.position()) : measured;
        // z from the stereo pair: the laparoscope is calibrated, so triangulate the current
        // estimate.
        const double disparity = s(0) - s(2);
        const double z_left = disparity > 1e-9 ? o.baseline / disparity : -1.0;
        command = servo.step(s, s_goal, z_left, z_left, T_right_left, R_E_left, depth);
      } else {
        command =
            servo.step_position(Ts.translation() + o.kinematic_bias, o.target, R_E_left, depth);
      }
      apply_twist(chain, command, dt, q, sub == 0 ? &sample : nullptr);
      if (o.use_predictor) predictor.predict(dt);
    }
  }
};

ServoSimulationResult simulate_instrument(const ServoSimulationOptions& o,
                                          const ProgressCallback& progress) {
  const InstrumentTask task(o);
  const camera::PinholeCamera& cam = task.cam;
  auto q0 = robot::rcm_inverse_kinematics(task.chain, o.instrument_start);
  check_argument(q0.has_value(), "simulate_servo: instrument start coincides with the trocar");
  robot::JointVector q = *q0;
  ServoSimulationResult result;
  result.goal_left = cam.ideal_pixel(task.s_goal.head<2>());
  result.goal_right = cam.ideal_pixel(task.s_goal.tail<2>());
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  FeaturePredictor<4> predictor(predictor_options(o));
  Stopwatch watch;
  bool image_based = false;
  for (int k = 0; k < o.iterations; ++k) {
    const Eigen::Isometry3d T = task.chain.forward_kinematics(q);
    const Eigen::Vector3d p_left = T.translation(), p_right = task.T_right_left * p_left;
    ServoSample sample;
    sample.time = k / o.vision_rate_hz;
    sample.pixel_left = cam.ideal_pixel(project(p_left));
    sample.pixel_right = cam.ideal_pixel(project(p_right));
    // Switch once (4.3: PBVS drives it into the view).
    image_based = image_based || visible_in_both(o, p_left, p_right, sample);
    sample.image_based = image_based;
    sample.error_px = std::max((sample.pixel_left - result.goal_left).norm(),
                               (sample.pixel_right - result.goal_right).norm());
    Eigen::Vector4d measured;
    measured << cam.pixel_to_distorted(
        sample.pixel_left + o.feature_noise_px * Eigen::Vector2d(noise(rng), noise(rng))),
        cam.pixel_to_distorted(sample.pixel_right +
                               o.feature_noise_px * Eigen::Vector2d(noise(rng), noise(rng)));
    if (image_based) predictor.correct(measured);
    task.run_substeps(measured, image_based, predictor, q, sample);
    sample.rcm_distance =
        robot::rcm_distance(task.chain.forward_kinematics(q), o.instrument_trocar);
    result.samples.push_back(sample);
    report_progress(progress, static_cast<std::size_t>(k + 1),
                    static_cast<std::size_t>(o.iterations), "servo");
  }
  result.final_error_3d = (task.chain.forward_kinematics(q).translation() - o.target).norm();
  finish_summary(result);
  result.seconds = watch.seconds();
  return result;
}

ServoSimulationResult simulate_camera(const ServoSimulationOptions& o,
                                      const ProgressCallback& progress) {
  const CameraServo servo(servo_options(o));
  const camera::PinholeCamera cam = laparoscope(o);
  const Eigen::Vector3d trocar = Eigen::Vector3d::Zero();
  const robot::SerialChain chain = robot::make_rcm_instrument(Eigen::Isometry3d::Identity());
  robot::JointVector q(4);
  q << o.camera_pivots.x(), o.camera_pivots.y(), o.camera_depth, 0.0;
  ServoSimulationResult result;
  result.goal_left = cam.ideal_pixel(Eigen::Vector2d::Zero());
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  FeaturePredictor<2> predictor(predictor_options(o));
  const int substeps = substeps_per_frame(o);
  const double dt = 1.0 / (o.vision_rate_hz * substeps);
  Stopwatch watch;
  for (int k = 0; k < o.iterations; ++k) {
    const Eigen::Vector3d p_cam = chain.forward_kinematics(q).inverse() * o.camera_feature_point;
    check_argument(p_cam.z() > 0.0, "simulate_servo: the instrument tip is behind the laparoscope");
    ServoSample sample;
    sample.time = k / o.vision_rate_hz;
    sample.pixel_left = cam.ideal_pixel(project(p_cam));
    sample.image_based = true;
    sample.error_px = (sample.pixel_left - result.goal_left).norm();
    const Eigen::Vector2d measured = cam.pixel_to_distorted(
        sample.pixel_left + o.feature_noise_px * Eigen::Vector2d(noise(rng), noise(rng)));
    predictor.correct(measured);
    for (int sub = 0; sub < substeps; ++sub) {
      const Eigen::Isometry3d Ts = chain.forward_kinematics(q);
      const double depth = robot::insertion_depth(Ts, trocar);
      const double z = (Ts.inverse() * o.camera_feature_point).z();  // from the stereo laparoscope
      const Eigen::Vector2d s = o.use_predictor ? Eigen::Vector2d(predictor.position()) : measured;
      const ServoCommand command = servo.step(s, z, depth);
      apply_twist(chain, command, dt, q, sub == 0 ? &sample : nullptr);
      if (o.use_predictor) predictor.predict(dt);
    }
    sample.rcm_distance = robot::rcm_distance(chain.forward_kinematics(q), trocar);
    result.samples.push_back(sample);
    report_progress(progress, static_cast<std::size_t>(k + 1),
                    static_cast<std::size_t>(o.iterations), "servo");
  }
  finish_summary(result);
  result.seconds = watch.seconds();
  return result;
}

}  // namespace

ServoSimulationResult simulate_servo(const ServoSimulationOptions& options,
                                     const ProgressCallback& progress) {
  check_options(options, "ServoSimulationOptions");
  return options.task == ServoTask::kInstrument ? simulate_instrument(options, progress)
                                                : simulate_camera(options, progress);
}

}  // namespace onlinesurg::control

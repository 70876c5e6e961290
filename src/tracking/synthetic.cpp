#include "onlinesurg/tracking/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/robot/arm.hpp"
#include "onlinesurg/robot/instrument.hpp"

namespace onlinesurg::tracking {
namespace {

constexpr int kMargin = 24;                         // px of breathing motion room
constexpr double kWristMm = 5.0;                    // metallic wrist between shaft end and jaws
constexpr double kJawMm = 11.0;                     // jaw length
const Eigen::Vector3d kTrocar(-80.0, -95.0, 70.0);  // mm, camera frame, outside the view

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

cv::Point2f to_cv(const Eigen::Vector2d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y())};
}

// Projects without failing (points used here are in front of the camera by construction).
Eigen::Vector2d project(const camera::PinholeCamera& cam, const Eigen::Vector3d& p) {
  const auto uv = cam.project(p);
  return uv ? *uv : Eigen::Vector2d(-1e4, -1e4);
}

void fill_poly(cv::Mat& image, const std::vector<Eigen::Vector2d>& pts, const cv::Scalar& color) {
  std::vector<cv::Point> poly;
  for (const auto& p : pts) {
    poly.emplace_back(cvRound(std::clamp(p.x(), -1e4, 1e4) * 16),
                      cvRound(std::clamp(p.y(), -1e4, 1e4) * 16));
  }
  cv::fillConvexPoly(image, poly, color, cv::LINE_AA, 4);
}

}  // namespace

ShaftColor parse_shaft_color(const std::string& name) {
  if (name == "dark-grey") return ShaftColor::kDarkGrey;
  if (name == "black") return ShaftColor::kBlack;
  if (name == "blue") return ShaftColor::kBlue;
  if (name == "metallic") return ShaftColor::kMetallic;
  if (name == "green") return ShaftColor::kGreen;
  throw InvalidArgument("shaft colour must be dark-grey, black, blue, metallic or green, got '" +
                        name + "'");
}

std::string to_string(ShaftColor color) {
  return enum_name(color, {"dark-grey", "black", "blue", "metallic", "green"});
}

cv::Scalar shaft_bgr(ShaftColor color) {
  switch (color) {
    case ShaftColor::kDarkGrey:
      return {78, 74, 72};
    case ShaftColor::kBlack:
      return {34, 32, 32};
    case ShaftColor::kBlue:
      return {150, 90, 40};
    case ShaftColor::kMetallic:
      return {150, 150, 155};
    case ShaftColor::kGreen:
      return {70, 130, 60};
  }
  return {80, 80, 80};
}

camera::PinholeCamera synthetic_camera() {
  return camera::PinholeCamera(720, 576, {520.0, 520.0, 359.5, 287.5, 0.0});
}

bool SyntheticOptions::is_valid(std::string* why) const {
  if (frames < 1 || frames > 100000) return invalid(why, "frames must be in [1, 100000]");
  if (!(fps > 0.0) || !std::isfinite(fps)) return invalid(why, "fps must be > 0");
  if (!(bias_min_px >= 0.0) || !(bias_max_px >= bias_min_px) || !std::isfinite(bias_max_px)) {
    return invalid(why, "need 0 <= bias_min_px <= bias_max_px");
  }
  if (!(prediction_noise_px >= 0.0) || !std::isfinite(prediction_noise_px))
    return invalid(why, "prediction_noise_px must be >= 0");
  if (!(image_noise >= 0.0) || !std::isfinite(image_noise))
    return invalid(why, "image_noise must be >= 0");
  if (!(base_rotation_error_deg >= 0.0) || !std::isfinite(base_rotation_error_deg))
    return invalid(why, "base_rotation_error_deg must be >= 0");
  if (!(base_translation_error_mm >= 0.0) || !std::isfinite(base_translation_error_mm))
    return invalid(why, "base_translation_error_mm must be >= 0");
  if (!(encoder_noise_rad >= 0.0) || !std::isfinite(encoder_noise_rad))
    return invalid(why, "encoder_noise_rad must be >= 0");
  return true;
}

cv::Mat make_tissue_texture(int width, int height, int margin, std::uint64_t seed) {
  check_argument(width > 0 && height > 0 && margin >= 0, "make_tissue_texture: bad size");
  const int W = width + 2 * margin, H = height + 2 * margin;
  cv::RNG rng(seed * 2654435761ULL + 17);
  // Low-frequency shading: random coarse grids upsampled (two octaves).
  cv::Mat shade(H, W, CV_32F, cv::Scalar(0));
  for (const int cells : {6, 18}) {
    cv::Mat coarse(cells, cells * W / H + 1, CV_32F);
    rng.fill(coarse, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::Mat up;
    cv::resize(coarse, up, cv::Size(W, H), 0, 0, cv::INTER_CUBIC);
    shade += up * (cells == 6 ? 0.22f : 0.08f);
  }
  cv::Mat image(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y) {
    const float* s = shade.ptr<float>(y);
    auto* out = image.ptr<cv::Vec3b>(y);
    for (int x = 0; x < W; ++x) {
      const float k = 1.0f + s[x];
      out[x] = cv::Vec3b(cv::saturate_cast<uchar>(62 * k), cv::saturate_cast<uchar>(68 * k),
                         cv::saturate_cast<uchar>(178 * k));
    }
  }
  // Vessels: dark red random walks.
  for (int v = 0; v < 9; ++v) {
    cv::Point2f p(rng.uniform(0.f, static_cast<float>(W)), rng.uniform(0.f, static_cast<float>(H)));
    float angle = rng.uniform(0.f, 6.28f);
    const int thickness = rng.uniform(1, 4);
    for (int k = 0; k < 40; ++k) {
      angle += rng.uniform(-0.35f, 0.35f);
      const cv::Point2f q = p + 12.f * cv::Point2f(std::cos(angle), std::sin(angle));
      cv::line(image, p, q, cv::Scalar(40, 38, 120), thickness, cv::LINE_AA);
      p = q;
    }
  }
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);
  // Specular highlights on the wet tissue.
  for (int k = 0; k < 14; ++k) {
    const cv::Point c(rng.uniform(0, W), rng.uniform(0, H));
    const cv::Size axes(rng.uniform(2, 9), rng.uniform(2, 6));
    cv::ellipse(image, c, axes, rng.uniform(0.0, 180.0), 0, 360, cv::Scalar(235, 240, 250), -1,
                cv::LINE_AA);
  }
  return image;
}

namespace {

/// The camera's window into the (larger) tissue texture, shifted by (dx, dy) px of breathing.
cv::Mat background_window(const camera::PinholeCamera& cam, const cv::Mat& background, int dx,
                          int dy) {
  const int W = cam.width(), H = cam.height();
  check_argument(background.type() == CV_8UC3 && background.cols >= W && background.rows >= H,
                 "render_instrument_frame: background must be CV_8UC3 and at least the image size");
  const int mx = (background.cols - W) / 2, my = (background.rows - H) / 2;
  const int ox = std::clamp(mx + dx, 0, background.cols - W),
            oy = std::clamp(my + dy, 0, background.rows - H);
  return background(cv::Rect(ox, oy, W, H)).clone();
}

/// The metallic wrist and the two jaws opened by `clasper_rad` (drawn first: the shaft end covers
/// their root).
void draw_wrist_and_jaws(cv::Mat& image, const camera::PinholeCamera& cam, const ShaftAxis& axis,
                         double clasper_rad) {
  const Eigen::Vector3d d = axis.direction.normalized();
  const Eigen::Vector3d end = axis.distal_end_mm;
  auto perp_at = [&](const Eigen::Vector3d& p) { return d.cross(p).normalized(); };
  const Eigen::Vector3d wrist_end = end - d * kWristMm;
  const double wr = 0.72 * axis.radius_mm;
  const cv::Scalar silver(196, 198, 204), silver_dark(120, 122, 128);
  fill_poly(image,
            {project(cam, end + wr * perp_at(end)), project(cam, end - wr * perp_at(end)),
             project(cam, wrist_end - wr * perp_at(wrist_end)),
             project(cam, wrist_end + wr * perp_at(wrist_end))},
            silver_dark);
  const Eigen::Vector3d side = perp_at(wrist_end);
  // The jaws open about the direction towards the functional part's centre (−d for a straight
  // wrist; the joint-space model yaws them).
  Eigen::Vector3d jaw_axis = axis.tip_mm - wrist_end;
  jaw_axis = jaw_axis.norm() > 1e-9 ? Eigen::Vector3d(jaw_axis.normalized()) : Eigen::Vector3d(-d);
  for (const double sgn : {1.0, -1.0}) {
    const double half = 0.5 * clasper_rad * sgn;
    const Eigen::Vector3d jaw_dir =
        (jaw_axis * std::cos(half) + side * std::sin(half)).normalized();
    const Eigen::Vector3d tip = wrist_end + kJawMm * jaw_dir;
    const Eigen::Vector3d w = side * (0.45 * axis.radius_mm);
    fill_poly(image,
              {project(cam, wrist_end + w), project(cam, wrist_end - w),
               project(cam, tip - 0.3 * w), project(cam, tip + 0.3 * w)},
              silver);
  }
}

/// The shaft's outline in the image: the two silhouette points at the distal end (e1, e2) and at
/// the proximal end (p1, p2).
struct ShaftOutline {
  Eigen::Vector2d e1, e2, p1, p2;
};

ShaftOutline shaft_outline(const camera::PinholeCamera& cam, const ShaftAxis& axis) {
  const Eigen::Vector3d d = axis.direction.normalized();
  const Eigen::Vector3d end = axis.distal_end_mm;
  // Proximal end of the drawn shaft: where it meets the trocar plane (well outside the view).
  const Eigen::Vector3d prox = end + d * std::max(20.0, (kTrocar - end).dot(d));
  auto perp_at = [&](const Eigen::Vector3d& p) { return d.cross(p).normalized(); };
  return {project(cam, end + axis.radius_mm * perp_at(end)),
          project(cam, end - axis.radius_mm * perp_at(end)),
          project(cam, prox + axis.radius_mm * perp_at(prox)),
          project(cam, prox - axis.radius_mm * perp_at(prox))};
}

/// Blends the shaded cylinder into `image` inside `box` where the antialiased `mask` covers it:
/// Lambert shading across the shaft plus a specular stripe.
void shade_cylinder(cv::Mat& image, const cv::Rect& box, const cv::Mat& mask, const ShaftOutline& o,
                    const cv::Scalar& base) {
  const Eigen::Vector2d c_end = 0.5 * (o.e1 + o.e2), c_prox = 0.5 * (o.p1 + o.p2);
  const Eigen::Vector2d ax = (c_prox - c_end).normalized();
  const Eigen::Vector2d nrm(-ax.y(), ax.x());
  const double w_end = 0.5 * (o.e1 - o.e2).norm(), w_prox = 0.5 * (o.p1 - o.p2).norm();
  const double len = (c_prox - c_end).norm();
  for (int y = 0; y < box.height; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    auto* out = image.ptr<cv::Vec3b>(box.y + y) + box.x;
    for (int x = 0; x < box.width; ++x) {
      if (m[x] == 0) continue;
      const Eigen::Vector2d q(box.x + x - c_end.x(), box.y + y - c_end.y());
      const double along = std::clamp(q.dot(ax) / len, 0.0, 1.0);
      const double half = w_end + along * (w_prox - w_end);
      const double nu = std::clamp(q.dot(nrm) / half, -1.0, 1.0);
      const double lambert = 0.55 + 0.45 * std::sqrt(1.0 - nu * nu);
      const double spec = 90.0 * std::exp(-std::pow((nu + 0.4) / 0.09, 2));
      const double alpha = m[x] / 255.0;
      for (int c = 0; c < 3; ++c) {
        const double v = base[c] * lambert + spec;
        out[x][c] = cv::saturate_cast<uchar>(alpha * v + (1.0 - alpha) * out[x][c]);
      }
    }
  }
}

/// The shaft: a shaded cylinder with a specular stripe, clipped to the image.
void draw_shaft(cv::Mat& image, const camera::PinholeCamera& cam, const ShaftAxis& axis,
                ShaftColor color) {
  const ShaftOutline o = shaft_outline(cam, axis);
  std::vector<cv::Point> poly;
  for (const auto& p : {o.e1, o.p1, o.p2, o.e2}) {
    poly.emplace_back(cvRound(std::clamp(p.x(), -1e4, 1e4)), cvRound(std::clamp(p.y(), -1e4, 1e4)));
  }
  const cv::Rect box = cv::boundingRect(poly) & cv::Rect(0, 0, cam.width(), cam.height());
  if (box.area() <= 0) return;
  cv::Mat mask(box.size(), CV_8U, cv::Scalar(0));
  std::vector<cv::Point> local;
  for (const auto& p : {o.e1, o.p1, o.p2, o.e2}) {
    local.emplace_back(cvRound((p.x() - box.x) * 16), cvRound((p.y() - box.y) * 16));
  }
  cv::fillConvexPoly(mask, local, cv::Scalar(255), cv::LINE_AA, 4);
  shade_cylinder(image, box, mask, o, shaft_bgr(color));
}

/// Gaussian sensor noise of σ `image_noise` grey levels, deterministic in `noise_seed`.
void add_sensor_noise(cv::Mat& image, double image_noise, std::uint64_t noise_seed) {
  cv::Mat noise(image.size(), CV_16SC3);
  cv::RNG rng(noise_seed * 0x9E3779B97F4A7C15ULL + 1);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, image_noise);
  cv::Mat sum;
  image.convertTo(sum, CV_16SC3);
  sum += noise;
  sum.convertTo(image, CV_8UC3);
}

}  // namespace

cv::Mat render_instrument_frame(const camera::PinholeCamera& cam, const ShaftAxis& axis,
                                double clasper_rad, ShaftColor color, const cv::Mat& background,
                                int dx, int dy, double image_noise, std::uint64_t noise_seed) {
  cv::Mat image = background_window(cam, background, dx, dy);
  draw_wrist_and_jaws(image, cam, axis, clasper_rad);
  draw_shaft(image, cam, axis, color);
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0.7);
  if (image_noise > 0.0) add_sensor_noise(image, image_noise, noise_seed);
  return image;
}

namespace {

/// The distal end's path at path parameter τ: smooth, aperiodic motion in front of the camera, mm.
Eigen::Vector3d distal_end_on_path(double tau) {
  return Eigen::Vector3d(8.0 + 28.0 * std::sin(0.55 * tau + 0.3) + 6.0 * std::sin(1.7 * tau),
                         10.0 + 22.0 * std::sin(0.43 * tau + 1.1) + 5.0 * std::cos(1.3 * tau),
                         105.0 + 18.0 * std::sin(0.31 * tau + 0.5));
}

/// Frame i of the exit from the view (exit_len frames from exit_first): the distal end retracted
/// along the shaft towards the trocar, out of the view and back.
Eigen::Vector3d retracted(const Eigen::Vector3d& end, const Eigen::Vector3d& dir, int i,
                          int exit_first, int exit_len) {
  const double x = static_cast<double>(i - exit_first) / exit_len;
  const double r = smoothstep(std::min(1.0, 3.0 * x)) * smoothstep(std::min(1.0, 3.0 * (1.0 - x)));
  Eigen::Vector3d out = end;
  out += dir * (0.85 * (kTrocar - end).norm() * r);
  return out;
}

/// The joint-space model: a six-axis arm carries the needle driver (80 mm flange → mount), another
/// carries the laparoscope (380 mm flange → optical centre) in a fixed configuration.
struct JointSpaceRig {
  robot::InstrumentGeometry wrist{.shaft_length_mm = 300.0,
                                  .shaft_radius_mm = 4.0,
                                  .wrist_length_mm = kWristMm,
                                  .jaw_length_mm = kJawMm,
                                  .model_length_mm = 60.0};
  robot::SerialChain arm = robot::six_axis_arm(
      make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 80.0)));
  robot::SerialChain camera_arm = robot::six_axis_arm(
      make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 380.0)));
  JointReadings::CameraVector q_camera;
  robot::JointVector q_arm = robot::JointVector(kArmJoints);  // the arm's current configuration
  Eigen::Isometry3d T_C_IB = Eigen::Isometry3d::Identity();

  JointSpaceRig() {
    q_camera << 0.3, std::numbers::pi / 4, std::numbers::pi, 0.0, std::numbers::pi / 4, 0.0;
    q_arm << 0.0, std::numbers::pi / 4, std::numbers::pi, 0.0, std::numbers::pi / 4, 0.0;  // PUMA
  }

  /// The mount: on the shaft axis, shaft_length before the distal end, z into the patient.
  [[nodiscard]] Eigen::Isometry3d mount(const Eigen::Vector3d& end,
                                        const Eigen::Vector3d& dir) const {
    const Eigen::Vector3d z = -dir;
    const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - z.x() * z).normalized();
    Eigen::Matrix3d R;
    R << x, z.cross(x), z;
    return make_transform(R, end - wrist.shaft_length_mm * z);
  }

  /// Places the instrument robot so that its nominal configuration holds the first mount pose;
  /// the calibrated description's base-to-base transform is off by the options' two errors.
  void place(const Eigen::Isometry3d& T_C_M, const SyntheticOptions& options,
             const camera::PinholeCamera& camera, std::optional<HybridKinematics>& true_robot,
             std::optional<HybridKinematics>& calibrated_robot) {
    T_C_IB = T_C_M * arm.forward_kinematics(q_arm).inverse();
    const Eigen::Isometry3d T_CB_IB =
        camera_arm.forward_kinematics(robot::JointVector(q_camera)) * T_C_IB;
    true_robot.emplace(arm, wrist, camera_arm, T_CB_IB, camera);
    calibrated_robot.emplace(true_robot->with_base_to_base(
        T_CB_IB *
        calibration_error(options.base_rotation_error_deg, options.base_translation_error_mm)));
  }

  /// The exact joint readings of frame i (time t) that hold the mount at T_C_M: the arm by inverse
  /// kinematics from the previous frame's configuration, roll and yaw scripted, jaws at
  /// `clasper_rad`.
  JointReadings solve(int i, double t, const Eigen::Isometry3d& T_C_M, double clasper_rad) {
    const auto ik = robot::arm_inverse_kinematics(arm, T_C_IB.inverse() * T_C_M, q_arm);
    check_argument(ik.has_value(), "SyntheticSequence: inverse kinematics failed at frame ", i);
    q_arm = *ik;
    JointReadings q;
    q.time_s = t;
    const double yaw = 0.25 * std::sin(0.7 * t + 0.4);
    const double roll = 0.3 * std::sin(0.4 * t);
    q.instrument << q_arm(0), q_arm(1), q_arm(2), q_arm(3), q_arm(4), q_arm(5), roll, 0.0,
        yaw + 0.5 * clasper_rad, yaw - 0.5 * clasper_rad;
    q.camera = q_camera;
    return q;
  }
};

/// The readings with Gaussian encoder noise of σ `sigma` rad on every arm joint.
JointReadings with_encoder_noise(const JointReadings& q, double sigma, Random& rng) {
  JointReadings noisy = q;
  for (int k = 0; k < kArmJoints; ++k) {
    noisy.instrument(k) += rng.normal(0.0, sigma);
    noisy.camera(k) += rng.normal(0.0, sigma);
  }
  return noisy;
}

/// The true axis of a straight instrument whose distal end is at `end`, shaft along `dir`.
ShaftAxis straight_axis(const Eigen::Vector3d& end, const Eigen::Vector3d& dir) {
  ShaftAxis axis;
  axis.distal_end_mm = end;
  axis.direction = dir;
  axis.radius_mm = 4.0;
  axis.model_length_mm = 60.0;
  axis.tip_mm = end - dir * (kWristMm + 0.5 * kJawMm);
  return axis;
}

/// Breathing motion of the background at time t, px (a 4 s cycle).
Eigen::Vector2i breathing_offset(double t) {
  return Eigen::Vector2i(
      static_cast<int>(std::lround(6.0 * std::sin(2.0 * std::numbers::pi * t / 4.0))),
      static_cast<int>(std::lround(9.0 * std::sin(2.0 * std::numbers::pi * t / 4.0 + 0.4))));
}

/// Kinematic prediction of the true axis: smooth position-dependent bias of bias_min..bias_max
/// px in the image, a small deflection of the axis, and noise. `f`: focal length, px.
KinematicPrediction biased_prediction(const SyntheticOptions& options, const ShaftAxis& true_axis,
                                      const Eigen::Vector3d& end, const Eigen::Vector3d& dir,
                                      double f, const camera::PinholeCamera& camera, double t,
                                      Random& rng) {
  const double phase1 = 0.071 * end.x() + 0.053 * end.y() + 0.041 * end.z();
  const double phase2 = 0.043 * end.x() - 0.061 * end.y() + 0.029 * end.z();
  const double mid = 0.5 * (options.bias_min_px + options.bias_max_px);
  const double amp = 0.5 * (options.bias_max_px - options.bias_min_px);
  const double magnitude = mid + amp * std::sin(phase1);
  const double angle = 0.7 + 1.3 * std::sin(phase2);
  const double scale = end.z() / f;  // mm per px at the distal end
  Eigen::Vector3d bias(magnitude * std::cos(angle) * scale, magnitude * std::sin(angle) * scale,
                       0.0);
  const Eigen::Vector3d noise(rng.normal(0.0, options.prediction_noise_px * scale),
                              rng.normal(0.0, options.prediction_noise_px * scale), 0.0);
  ShaftAxis predicted = true_axis;
  predicted.distal_end_mm = end + bias + noise;
  const Eigen::Vector3d deflection(0.03 * std::sin(phase2 + 0.5), 0.03 * std::cos(phase1), 0.0);
  predicted.direction =
      (dir + deflection + Eigen::Vector3d(rng.normal(0, 0.002), rng.normal(0, 0.002), 0))
          .normalized();
  predicted.tip_mm = predicted.distal_end_mm - predicted.direction * (kWristMm + 0.5 * kJawMm);
  return *project_axis(predicted, camera, t);
}

}  // namespace

SyntheticSequence::SyntheticSequence(const SyntheticOptions& options)
    : options_(options), camera_(synthetic_camera()) {
  check_options(options_, "SyntheticOptions");
  texture_ = make_tissue_texture(camera_.width(), camera_.height(), kMargin, options_.seed);
  occluder_texture_ =
      make_tissue_texture(camera_.width(), camera_.height(), kMargin, options_.seed + 1000);
  const int N = options_.frames;
  const double dt = 1.0 / options_.fps;
  Random rng(options_.seed);
  const double f = camera_.intrinsics().fx;
  // Path parameter τ: advances at a steady rate and reverses at the direction changes.
  const std::vector<int> reversals = {N * 21 / 100, N * 45 / 100, N * 69 / 100};
  double tau = 0.0, speed = 1.0;
  const int exit_first = N * 80 / 100, exit_len = std::max(4, N * 12 / 100);
  occlusion_first_ = options_.occlusion ? N * 54 / 100 : -1;
  occlusion_last_ = options_.occlusion ? occlusion_first_ + std::max(2, N * 56 / 1000) : -1;
  truth_.resize(static_cast<std::size_t>(N));
  prediction_.resize(static_cast<std::size_t>(N));
  breathing_.resize(static_cast<std::size_t>(N));
  JointSpaceRig rig;
  if (options_.joint_space) {
    joints_.resize(static_cast<std::size_t>(N));
    true_joints_.resize(static_cast<std::size_t>(N));
  }
  for (int i = 0; i < N; ++i) {
    const auto at = static_cast<std::size_t>(i);
    const double t = i * dt;
    if (options_.direction_changes &&
        std::find(reversals.begin(), reversals.end(), i) != reversals.end())
      speed = -speed;
    tau += speed * dt;
    Eigen::Vector3d end = distal_end_on_path(tau);
    const Eigen::Vector3d dir = (kTrocar - end).normalized();
    if (options_.exit_view && i >= exit_first && i < exit_first + exit_len)
      end = retracted(end, dir, i, exit_first, exit_len);
    SyntheticTruth& truth = truth_[at];
    truth.axis = straight_axis(end, dir);
    truth.clasper_rad = 0.35 + 0.3 * std::sin(0.9 * t);
    if (options_.joint_space) {
      const Eigen::Isometry3d T_C_M = rig.mount(end, dir);
      if (i == 0) rig.place(T_C_M, options_, camera_, true_robot_, calibrated_robot_);
      const JointReadings q = rig.solve(i, t, T_C_M, truth.clasper_rad);
      truth.axis = true_robot_->instrument_in_camera(q)->axis;
      true_joints_[at] = q;
      joints_[at] = with_encoder_noise(q, options_.encoder_noise_rad, rng);
    }
    const auto proj = project_axis(truth.axis, camera_, t);
    truth.state = state_from_prediction(*proj);
    truth.tip = proj->tip;
    breathing_[at] = breathing_offset(t);
    prediction_[at] = biased_prediction(options_, truth.axis, end, dir, f, camera_, t, rng);
    if (options_.joint_space) {
      const auto p = calibrated_robot_->predict(joints_[at]);
      check_argument(p.has_value(), "SyntheticSequence: prediction behind the camera at frame ", i);
      prediction_[at] = *p;
    }
  }
  if (options_.occlusion) {
    // A fold of tissue that covers the distal end and the first ~200 px of the shaft.
    const SyntheticTruth& at = truth_[static_cast<std::size_t>(occlusion_first_)];
    occluder_centre_ = at.state.end() + 60.0 * at.state.axis();
    occluder_radius_ = 230.0;
  }
  for (int i = 0; i < N; ++i) {
    SyntheticTruth& truth = truth_[static_cast<std::size_t>(i)];
    const Eigen::Vector2d e = truth.state.end();
    const bool in_view = camera_.contains(e, 2.0);
    truth.occluded = options_.occlusion && i >= occlusion_first_ && i < occlusion_last_;
    truth.visible = in_view && !truth.occluded;
  }
}

const SyntheticTruth& SyntheticSequence::truth(int frame) const {
  check_argument(frame >= 0 && frame < size(), "SyntheticSequence: frame ", frame, " out of [0, ",
                 size(), ")");
  return truth_[static_cast<std::size_t>(frame)];
}

const KinematicPrediction& SyntheticSequence::prediction(int frame) const {
  check_argument(frame >= 0 && frame < size(), "SyntheticSequence: frame ", frame, " out of [0, ",
                 size(), ")");
  return prediction_[static_cast<std::size_t>(frame)];
}

cv::Mat SyntheticSequence::render(int frame) const {
  const SyntheticTruth& truth = this->truth(frame);
  const Eigen::Vector2i b = breathing_[static_cast<std::size_t>(frame)];
  cv::Mat image = render_instrument_frame(
      camera_, truth.axis, truth.clasper_rad, options_.color, texture_, b.x(), b.y(),
      options_.image_noise, options_.seed * 100003ULL + static_cast<std::uint64_t>(frame));
  if (truth.occluded) {
    cv::Mat mask(image.size(), CV_8U, cv::Scalar(0));
    cv::ellipse(mask, to_cv(occluder_centre_),
                cv::Size(cvRound(occluder_radius_), cvRound(0.8 * occluder_radius_)), 25.0, 0, 360,
                cv::Scalar(255), -1, cv::LINE_AA);
    const cv::Mat patch = occluder_texture_(cv::Rect(kMargin, kMargin, image.cols, image.rows));
    for (int y = 0; y < image.rows; ++y) {
      const uchar* m = mask.ptr<uchar>(y);
      const auto* src = patch.ptr<cv::Vec3b>(y);
      auto* dst = image.ptr<cv::Vec3b>(y);
      for (int x = 0; x < image.cols; ++x) {
        if (m[x] == 0) continue;
        const double a = m[x] / 255.0;
        for (int c = 0; c < 3; ++c)
          dst[x][c] = cv::saturate_cast<uchar>(a * 0.85 * src[x][c] + (1 - a) * dst[x][c]);
      }
    }
  }
  return image;
}

const JointReadings& SyntheticSequence::joints(int frame) const {
  check_argument(joint_space(), "SyntheticSequence: not a joint-space sequence");
  check_argument(frame >= 0 && frame < size(), "SyntheticSequence: frame ", frame, " out of [0, ",
                 size(), ")");
  return joints_[static_cast<std::size_t>(frame)];
}

const JointReadings& SyntheticSequence::true_joints(int frame) const {
  check_argument(joint_space(), "SyntheticSequence: not a joint-space sequence");
  check_argument(frame >= 0 && frame < size(), "SyntheticSequence: frame ", frame, " out of [0, ",
                 size(), ")");
  return true_joints_[static_cast<std::size_t>(frame)];
}

const HybridKinematics& SyntheticSequence::true_robot() const {
  check_argument(joint_space(), "SyntheticSequence: not a joint-space sequence");
  return *true_robot_;
}

const HybridKinematics& SyntheticSequence::calibrated_robot() const {
  check_argument(joint_space(), "SyntheticSequence: not a joint-space sequence");
  return *calibrated_robot_;
}

std::vector<std::pair<int, int>> SyntheticSequence::invisible_intervals() const {
  std::vector<std::pair<int, int>> out;
  int start = -1;
  for (int i = 0; i <= size(); ++i) {
    const bool vis = i == size() || truth_[static_cast<std::size_t>(i)].visible;
    if (!vis && start < 0) start = i;
    if (vis && start >= 0) {
      out.emplace_back(start, i);
      start = -1;
    }
  }
  return out;
}

}  // namespace onlinesurg::tracking

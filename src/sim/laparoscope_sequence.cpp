#include "onlinesurg/sim/laparoscope_sequence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "onlinesurg/camera/distortion.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/parallel.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/robot/serial_chain.hpp"
#include "onlinesurg/sim/procedural.hpp"

namespace onlinesurg::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kCylinderSegments = 48;
constexpr double kGamma = 2.2;

bool range_ok(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

/// Colour (BGR, linear) and reflectance of each part.
struct Look {
  Eigen::Vector3f colour;
  Material material;
};

/// A closed cylinder along local z from z0 to z1; side vertices shared around the circumference
/// (smooth normals), caps separate (flat).
TriangleMesh cylinder_mesh(double radius, double z0, double z1) {
  TriangleMesh m;
  const int n = kCylinderSegments;
  for (int ring = 0; ring < 2; ++ring) {
    const double z = ring == 0 ? z0 : z1;
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * kPi * i / n;
      m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.emplace_back(i, j, n + j);
    m.triangles.emplace_back(i, n + j, n + i);
  }
  for (int cap = 0; cap < 2; ++cap) {
    const double z = cap == 0 ? z0 : z1;
    const int centre = static_cast<int>(m.vertices.size());
    m.vertices.emplace_back(0.0f, 0.0f, static_cast<float>(z));
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * kPi * i / n;
      m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
    for (int i = 0; i < n; ++i) {
      const int a = centre + 1 + i, b = centre + 1 + (i + 1) % n;
      if (cap == 0) {
        m.triangles.emplace_back(centre, b, a);
      } else {
        m.triangles.emplace_back(centre, a, b);
      }
    }
  }
  return m;
}

/// A jaw: a box along local x from 0 to `length` between y = ya and y = yb (the opening direction:
/// the jaws turn about z), half width tapering from w0 to w1 along z; every face has its own
/// vertices (flat shading).
TriangleMesh jaw_mesh(double length, double ya, double yb, double w0, double w1) {
  auto corner = [&](int i, int j, int k) {
    const double w = i ? w1 : w0;
    return Eigen::Vector3f(static_cast<float>(i ? length : 0.0), static_cast<float>(j ? yb : ya),
                           static_cast<float>(k ? w : -w));
  };
  // Faces as corner index triples (i, j, k) of a quad, one orientation around each face.
  static constexpr int kFaces[6][4][3] = {
      {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}}, {{1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}},
      {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}, {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}},
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}};
  TriangleMesh m;
  for (const auto& face : kFaces) {
    const int base = static_cast<int>(m.vertices.size());
    for (const auto& c : face) m.vertices.push_back(corner(c[0], c[1], c[2]));
    m.triangles.emplace_back(base, base + 1, base + 2);
    m.triangles.emplace_back(base, base + 2, base + 3);
  }
  return m;
}

TriangleMesh transformed(TriangleMesh mesh, const Eigen::Isometry3d& T) {
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (auto& v : mesh.vertices) v = Tf * v;
  return mesh;
}

/// A frame with z along `axis` (unit) at `origin`.
Eigen::Isometry3d frame_along(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d ref =
      std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = ref.cross(axis).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = axis.cross(x);
  T.linear().col(2) = axis;
  T.translation() = origin;
  return T;
}

/// The tissue's surface relief (mm towards the camera): broad folds and a ridge.
double tissue_relief(double x, double y) {
  return 7.0 * std::sin(x / 23.0) * std::cos(y / 31.0) +
         4.0 * std::sin((x + 0.6 * y) / 17.0 + 1.0) +
         9.0 * std::exp(-((x + 30.0) * (x + 30.0)) / 300.0) +
         2.0 * std::sin(x / 5.0 + 0.3) * std::sin(y / 7.0);
}

/// Gaussian blur of a periodic image (OpenCV's filters have no wrap-around border).
cv::Mat blur_wrapped(const cv::Mat& image, double sigma) {
  const int pad = static_cast<int>(std::ceil(3.0 * sigma)) + 1;
  cv::Mat padded, blurred;
  cv::copyMakeBorder(image, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
  cv::GaussianBlur(padded, blurred, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
  return blurred(cv::Rect(pad, pad, image.cols, image.rows)).clone();
}

/// A tileable grey tissue texture: mottled low-frequency variation and darker vessels.
cv::Mat tissue_texture(std::uint64_t seed) {
  constexpr int kSize = 512;
  Random random(seed * 0x9E3779B97F4A7C15ULL + 3);
  cv::Mat noise(kSize, kSize, CV_32FC1), out(kSize, kSize, CV_32FC1, cv::Scalar(0.0));
  for (const double sigma : {24.0, 8.0, 2.5}) {
    for (int r = 0; r < kSize; ++r) {
      for (int c = 0; c < kSize; ++c) noise.at<float>(r, c) = static_cast<float>(random.normal());
    }
    const cv::Mat blurred = blur_wrapped(noise, sigma);
    cv::Scalar mean, stddev;
    cv::meanStdDev(blurred, mean, stddev);
    out += blurred * (0.06 / std::max(1e-9, stddev[0]));
  }
  out += 0.85;
  cv::Mat vessels(kSize, kSize, CV_32FC1, cv::Scalar(0.0));
  for (int v = 0; v < 14; ++v) {
    cv::Point2d p(random.uniform(0, kSize), random.uniform(0, kSize));
    double heading = random.uniform(0, 2 * kPi);
    const int thickness = 1 + static_cast<int>(random.index(4));
    for (int s = 0; s < 40; ++s) {
      heading += random.normal() * 0.25;
      const cv::Point2d q = p + 8.0 * cv::Point2d(std::cos(heading), std::sin(heading));
      cv::line(vessels, p, q, cv::Scalar(1.0), thickness, cv::LINE_AA);
      p = q;
    }
  }
  cv::GaussianBlur(vessels, vessels, cv::Size(), 1.2);
  out -= 0.35 * vessels;
  cv::max(out, 0.05, out);
  cv::min(out, 1.0, out);
  return out;
}

/// A low-frequency haze density in [0, 1], larger than the image for drifting.
cv::Mat haze_field(int width, int height, std::uint64_t seed) {
  Random random(seed * 0xD1B54A32D192ED03ULL + 11);
  cv::Mat noise(height * 2, width * 2, CV_32FC1);
  for (int r = 0; r < noise.rows; ++r) {
    for (int c = 0; c < noise.cols; ++c)
      noise.at<float>(r, c) = static_cast<float>(random.normal());
  }
  const double sigma = 0.08 * std::max(width, height);
  noise = blur_wrapped(noise, sigma);
  cv::normalize(noise, noise, 0.0, 1.0, cv::NORM_MINMAX);
  return noise;
}

}  // namespace

bool LaparoscopeSequenceOptions::is_valid(std::string* why) const {
  using detail::concat;
  if (width < 16 || width > 4096 || height < 16 || height > 4096)
    return invalid(why, concat("width and height must be in [16, 4096], got ", width, "x", height));
  if (!(focal_px >= 0.0) || !std::isfinite(focal_px))
    return invalid(why, concat("focal_px must be > 0 (0 = default), got ", focal_px));
  if (!distortion.all_finite()) return invalid(why, "distortion must be finite");
  if (frames < 1) return invalid(why, concat("frames must be >= 1, got ", frames));
  if (!(fps > 0.0) || !std::isfinite(fps))
    return invalid(why, concat("fps must be > 0, got ", fps));
  if (samples_per_side < 1 || samples_per_side > 8)
    return invalid(why, concat("samples_per_side must be in [1, 8], got ", samples_per_side));
  if (!instrument.is_valid(why)) return false;
  if (!motion.trocar_mm.allFinite() || !motion.centre_mm.allFinite() ||
      !(motion.amplitude_mm.array() >= 0.0).all() || !motion.amplitude_mm.allFinite())
    return invalid(why, "motion: trocar, centre must be finite and amplitudes >= 0");
  if (!(motion.period_s > 0.0) || !range_ok(motion.pitch_amplitude_rad, 0.0, 1.5) ||
      !range_ok(motion.roll_amplitude_rad, 0.0, kPi) || !range_ok(motion.clasper_max_rad, 0.0, 1.5))
    return invalid(why,
                   "motion: period_s > 0, pitch amplitude and clasper in [0, 1.5], roll in "
                   "[0, pi]");
  if (effects.motion_blur_subframes < 1 || effects.motion_blur_subframes > 16)
    return invalid(why, concat("effects.motion_blur_subframes must be in [1, 16], got ",
                               effects.motion_blur_subframes));
  if (!(effects.shutter > 0.0 && effects.shutter <= 1.0))
    return invalid(why, concat("effects.shutter must be in (0, 1], got ", effects.shutter));
  if (!(effects.smoke >= 0.0 && effects.smoke < 1.0))
    return invalid(why, concat("effects.smoke must be in [0, 1), got ", effects.smoke));
  if (!range_ok(tissue_distance_mm, 20.0, 1000.0))
    return invalid(why,
                   concat("tissue_distance_mm must be in [20, 1000], got ", tissue_distance_mm));
  if (!(light > 0.0 && light <= 10.0) || !(light_reference_mm > 0.0) ||
      !range_ok(ambient, 0.0, 1.0) || !range_ok(noise_sigma, 0.0, 50.0))
    return invalid(why,
                   "light in (0, 10], light_reference_mm > 0, ambient in [0, 1], "
                   "noise_sigma in [0, 50]");
  if (!range_ok(prediction_rotation_error_deg, 0.0, 90.0) ||
      !range_ok(prediction_translation_error_mm, 0.0, 1000.0) ||
      !range_ok(tip_marker_radius_mm, 0.0, 100.0))
    return invalid(why, "prediction errors and tip_marker_radius_mm must be finite and >= 0");
  if (threads < 0 || threads > 256)
    return invalid(why, concat("threads must be in [0, 256], got ", threads));
  if (second_instrument) {
    const SecondInstrument& s = *second_instrument;
    if (!s.trocar_mm.allFinite() || !range_ok(s.depth_fraction, 0.3, 0.95) ||
        !range_ok(s.reach_mm, 0.0, 200.0) || !(s.offset_mm > 0.0 && s.offset_mm <= 500.0) ||
        !range_ok(s.crossing_at, 0.0, 1.0) ||
        !(s.crossing_s > 0.0 && std::isfinite(s.crossing_s)) || !std::isfinite(s.phase_s) ||
        !(s.crossing_angle_deg == 0.0 ||
          (s.crossing_angle_deg > 0.0 && s.crossing_angle_deg < 180.0)))
      return invalid(why,
                     "second_instrument: trocar finite, depth_fraction in [0.3, 0.95], reach_mm in "
                     "[0, 200], offset_mm in (0, 500], crossing_at in [0, 1], crossing_s > 0, "
                     "phase_s finite, crossing_angle_deg 0 or in (0, 180)");
  }
  return true;
}

InstrumentFrames instrument_frames(const robot::InstrumentGeometry& geometry,
                                   const InstrumentPosture& posture) {
  // The conventions of tracking::HybridKinematics::instrument_in_camera (kinematics.hpp).
  const robot::SerialChain chain = robot::endowrist_chain(geometry);
  const double mean_yaw = 0.5 * (posture.jaw1_rad + posture.jaw2_rad);
  robot::JointVector w(3);
  w << posture.roll_rad, posture.pitch_rad, mean_yaw;
  InstrumentFrames out;
  out.T_C_E = posture.T_C_M * chain.frame(w, 1);
  Eigen::Matrix3d R_1_E;  // DH frame 1 → E: x_E = z_1, y_E = −x_1, z_E = −y_1
  R_1_E << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  out.T_C_E.linear() = out.T_C_E.linear() * R_1_E;
  out.T_C_W = posture.T_C_M * chain.frame(w, 3);
  auto jaw = [&](double yaw) {
    robot::JointVector qj(3);
    qj << posture.roll_rad, posture.pitch_rad, yaw;
    return Eigen::Isometry3d(posture.T_C_M * chain.frame(qj, 3));
  };
  out.T_C_J1 = jaw(posture.jaw1_rad);
  out.T_C_J2 = jaw(posture.jaw2_rad);
  out.tip_mm = out.T_C_W * Eigen::Vector3d(0.5 * geometry.jaw_length_mm, 0, 0);
  return out;
}

struct LaparoscopeSequence::Assets {
  std::vector<Eigen::Vector3f> sample_dirs;  ///< per pixel and sample, unit (NaN: failed)
  std::vector<Eigen::Vector3d> centre_dirs;  ///< per pixel, unit (NaN: failed)
  std::shared_ptr<const Texture> texture;
  TriangleMesh tissue;
  std::shared_ptr<const Scene> tissue_scene;  ///< the tissue, committed once (cache_tissue)
  cv::Mat haze;
  Look looks[10];
};

LaparoscopeSequence::LaparoscopeSequence(LaparoscopeSequence&&) noexcept = default;
LaparoscopeSequence& LaparoscopeSequence::operator=(LaparoscopeSequence&&) noexcept = default;
LaparoscopeSequence::~LaparoscopeSequence() = default;

namespace {

const LaparoscopeSequenceOptions& checked(const LaparoscopeSequenceOptions& o) {
  check_options(o, "LaparoscopeSequenceOptions");
  return o;
}

camera::PinholeCamera make_camera(const LaparoscopeSequenceOptions& o) {
  const double f = o.focal_px > 0.0 ? o.focal_px : 0.62 * o.width;
  return camera::PinholeCamera(o.width, o.height,
                               camera::Intrinsics{f, f, 0.5 * (o.width - 1), 0.5 * (o.height - 1)},
                               o.distortion);
}

void make_looks(Look* looks, const std::shared_ptr<const Texture>& texture, bool specular) {
  const double s = specular ? 1.0 : 0.0;
  auto material = [](double albedo, double ks, double shininess) {
    Material m;
    m.albedo = albedo;
    m.specular = ks;
    m.shininess = shininess;
    return m;
  };
  looks[0] = {{0, 0, 0}, material(0, 0, 1)};
  looks[1] = {{0.42f, 0.45f, 1.0f}, material(0.9, 0.22 * s, 35)};  // moist tissue
  looks[1].material.texture = texture;
  looks[2] = {{1.0f, 1.0f, 1.05f}, material(0.10, 0.30 * s, 25)};   // dark plastic shaft
  looks[3] = {{0.95f, 0.97f, 1.0f}, material(0.45, 0.85 * s, 60)};  // metal wrist
  looks[4] = looks[3];                                              // metal jaws
  looks[5] = looks[1];                                              // tissue fold
  looks[6] = {{0.2f, 1.0f, 0.2f}, material(1.0, 0, 1)};             // validation marker
  looks[7] = looks[2];  // the second instrument's shaft, wrist and jaws
  looks[8] = looks[3];
  looks[9] = looks[4];
}

/// The pixel mask (255) of the parts in [first, last].
cv::Mat part_mask(const cv::Mat& parts, LaparoscopePart first, LaparoscopePart last) {
  cv::Mat mask;
  cv::inRange(parts, static_cast<int>(first), static_cast<int>(last), mask);
  return mask;
}

}  // namespace

LaparoscopeSequence::LaparoscopeSequence(const LaparoscopeSequenceOptions& options)
    : options_(options),
      camera_(make_camera(checked(options))),
      assets_(std::make_unique<Assets>()) {
  std::string why;
  check_argument(camera_.distortion_invertible_over_image(&why),
                 "LaparoscopeSequenceOptions: distortion not invertible over the image: ", why);
  const int n = options_.samples_per_side;
  const int w = options_.width, h = options_.height;
  Random jitter(options_.seed + 101);
  std::vector<Eigen::Vector2d> samples, centres;
  samples.reserve(static_cast<std::size_t>(w) * h * n * n);
  centres.reserve(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      centres.emplace_back(c, r);
      for (int k = 0; k < n * n; ++k) {
        const double u = n == 1 ? 0.5 : (k % n + jitter.uniform()) / n;
        const double v = n == 1 ? 0.5 : (k / n + jitter.uniform()) / n;
        samples.emplace_back(c - 0.5 + u, r - 0.5 + v);
      }
    }
  }
  for (const auto& d : camera_.rays(samples)) assets_->sample_dirs.push_back(d.cast<float>());
  assets_->centre_dirs = camera_.rays(centres);
  auto texture = std::make_shared<Texture>();
  texture->image = tissue_texture(options_.seed);
  texture->texel_mm = 0.3;
  assets_->texture = texture;
  make_looks(assets_->looks, texture, options_.effects.specular);
  const double z = options_.tissue_distance_mm;
  assets_->tissue = height_field_mesh(tissue_relief, z, 1.3 * z, 140);
  if (options_.cache_tissue) {
    auto tissue = std::make_shared<Scene>();
    tissue->add_mesh(assets_->tissue, assets_->looks[1].material);
    tissue->commit();
    assets_->tissue_scene = std::move(tissue);
  }
  if (options_.effects.smoke > 0.0) assets_->haze = haze_field(w, h, options_.seed);
  // The prediction's calibration error: a rotation about a random axis and a translation.
  Random random(options_.seed * 31 + 5);
  const Eigen::Vector3d axis =
      Eigen::Vector3d(random.normal(), random.normal(), random.normal()).normalized();
  const Eigen::Vector3d shift =
      Eigen::Vector3d(random.normal(), random.normal(), random.normal()).normalized();
  T_error_.linear() =
      Eigen::AngleAxisd(options_.prediction_rotation_error_deg * kPi / 180.0, axis).matrix();
  T_error_.translation() = options_.prediction_translation_error_mm * shift;
  const double duration = options_.frames / options_.fps;
  if (options_.effects.occlusion) {
    occlusion_duration_s_ = std::min(1.4, 0.3 * duration);
    occlusion_start_s_ = 0.5 * duration - 0.5 * occlusion_duration_s_;
  }
  second_trocar_mm_ = SecondInstrument{}.trocar_mm;
  if (const auto& s = options_.second_instrument) {
    second_trocar_mm_ = s->crossing_angle_deg > 0.0 ? turned_second_trocar(*s) : s->trocar_mm;
  }
  for (int i = 0; i < options_.frames; ++i) truth_.push_back(make_truth(i / options_.fps));
}

Eigen::Vector3d LaparoscopeSequence::turned_second_trocar(const SecondInstrument& s) const {
  // At the middle of the crossing: the tracked shaft's image direction at its distal end, the
  // wanted second-shaft direction (that one turned by the angle), and the direction in the plane
  // across the line of sight through p that the camera images as it (J(p) ŝ = 0, so the part
  // along ŝ keeps the trocar's distance and elevation without changing the image direction).
  const double middle = s.crossing_at * options_.frames / options_.fps;
  const InstrumentFrames f = instrument_frames(options_.instrument, posture_at(middle));
  auto jacobian = [](const Eigen::Vector3d& x) {  // ∂(x/z, y/z)/∂x
    Eigen::Matrix<double, 2, 3> J;
    J << 1.0 / x.z(), 0.0, -x.x() / (x.z() * x.z()), 0.0, 1.0 / x.z(), -x.y() / (x.z() * x.z());
    return J;
  };
  const Eigen::Vector3d e = f.T_C_E.translation(), d = -f.T_C_E.linear().col(2);
  const Eigen::Vector2d a = (jacobian(e) * d).normalized();
  const double angle = s.crossing_angle_deg * kPi / 180.0;
  const Eigen::Vector2d b = Eigen::Rotation2Dd(angle) * a;
  const Eigen::Vector3d p = s.depth_fraction * f.tip_mm, sight = p.normalized();
  const Eigen::Vector3d u1 = sight.unitOrthogonal(), u2 = sight.cross(u1);
  Eigen::Matrix2d M;
  M.col(0) = jacobian(p) * u1;
  M.col(1) = jacobian(p) * u2;
  const Eigen::Vector2d c = M.inverse() * b;
  const Eigen::Vector3d across = (c.x() * u1 + c.y() * u2).normalized();
  const Eigen::Vector3d v = s.trocar_mm - p;
  const double along = v.dot(sight), distance = v.norm();
  return p + along * sight + std::sqrt(std::max(0.0, distance * distance - along * along)) * across;
}

const LaparoscopeTruth& LaparoscopeSequence::truth(int frame) const {
  check_argument(frame >= 0 && frame < size(), "LaparoscopeSequence: frame ", frame,
                 " out of range [0, ", size(), ")");
  return truth_[static_cast<std::size_t>(frame)];
}

Eigen::Vector3d LaparoscopeSequence::centre_ray(int col, int row) const {
  check_argument(col >= 0 && col < options_.width && row >= 0 && row < options_.height,
                 "LaparoscopeSequence::centre_ray: pixel out of range");
  return assets_->centre_dirs[static_cast<std::size_t>(row) * options_.width + col];
}

InstrumentPosture LaparoscopeSequence::posture_at(double t) const {
  const LaparoscopeMotion& m = options_.motion;
  const double w = 2.0 * kPi / m.period_s;
  const Eigen::Vector3d d =
      m.centre_mm + m.amplitude_mm.cwiseProduct(Eigen::Vector3d(
                        std::sin(w * t), std::sin(1.3 * w * t + 0.7), std::sin(0.7 * w * t + 1.1)));
  const Eigen::Vector3d z = (d - m.trocar_mm).normalized();
  InstrumentPosture p;
  p.T_C_M = frame_along(d - options_.instrument.shaft_length_mm * z, z);
  p.roll_rad = m.roll_amplitude_rad * std::sin(0.4 * w * t + 0.2);
  p.pitch_rad = m.pitch_amplitude_rad * std::sin(0.9 * w * t + 0.3);
  const double yaw = 0.3 * std::sin(0.6 * w * t);
  const double clasper = m.clasper_max_rad * (0.5 + 0.5 * std::sin(1.7 * w * t));
  p.jaw1_rad = yaw + 0.5 * clasper;
  p.jaw2_rad = yaw - 0.5 * clasper;
  return p;
}

LaparoscopeSequence::Fold LaparoscopeSequence::occluder(double t) const {
  if (occlusion_duration_s_ <= 0.0) return std::nullopt;
  const double s = (t - occlusion_start_s_) / occlusion_duration_s_;
  if (s < 0.0 || s > 1.0) return std::nullopt;
  // A fold of radius R at 60 % of the tip's depth sweeps across the tip's line of sight; the tip
  // is hidden while the line of sight passes within R of the centre (about the middle 60 %).
  const InstrumentFrames f = instrument_frames(options_.instrument, posture_at(t));
  const double radius = 0.1 * f.tip_mm.norm();
  const Eigen::Vector3d on_sight = 0.6 * f.tip_mm;
  const Eigen::Vector3d across = Eigen::Vector3d(1.0, 0.35, 0.0).normalized();
  return std::pair{Eigen::Vector3d(on_sight + (1.0 - 2.0 * s) * 1.6 * radius * across), radius};
}

std::optional<InstrumentPosture> LaparoscopeSequence::second_posture_at(double t) const {
  if (!options_.second_instrument) return std::nullopt;
  const SecondInstrument& s = *options_.second_instrument;
  // The point of the tip's line of sight the shaft crosses, and the side direction across the
  // shaft and the line of sight: the shaft axis passes `offset` beside that point along it.
  const Eigen::Vector3d tip = instrument_frames(options_.instrument, posture_at(t)).tip_mm;
  const Eigen::Vector3d p = s.depth_fraction * tip;
  const Eigen::Vector3d side = (p - second_trocar()).cross(tip).normalized();
  const double middle = s.crossing_at * options_.frames / options_.fps;
  const double sweep = std::clamp((t - middle) / s.crossing_s + 0.5, 0.0, 1.0);
  const Eigen::Vector3d q = p + (1.0 - 2.0 * sweep) * s.offset_mm * side;
  const Eigen::Vector3d z = (q - second_trocar()).normalized();
  const Eigen::Vector3d d = q + s.reach_mm * z;  // the distal end
  InstrumentPosture out = posture_at(t + s.phase_s);
  out.T_C_M = frame_along(d - options_.instrument.shaft_length_mm * z, z);
  return out;
}

LaparoscopeSequence::Instant LaparoscopeSequence::instant_at(double t) const {
  return {posture_at(t), occluder(t), second_posture_at(t)};
}

const Eigen::Vector3d& LaparoscopeSequence::second_trocar() const { return second_trocar_mm_; }

std::vector<TriangleMesh> LaparoscopeSequence::instrument_meshes(
    const InstrumentPosture& posture) const {
  return meshes_of(posture, options_.motion.trocar_mm);
}

std::vector<TriangleMesh> LaparoscopeSequence::second_instrument_meshes(
    const InstrumentPosture& posture) const {
  return meshes_of(posture, second_trocar());
}

std::vector<TriangleMesh> LaparoscopeSequence::meshes_of(const InstrumentPosture& posture,
                                                         const Eigen::Vector3d& trocar_mm) const {
  const robot::InstrumentGeometry& g = options_.instrument;
  const InstrumentFrames f = instrument_frames(g, posture);
  const double r = g.shaft_radius_mm;
  std::vector<TriangleMesh> meshes;
  // The shaft from just outside the trocar (the abdominal wall ends the view) to the distal end E.
  const double inside = (f.T_C_E.translation() - trocar_mm).norm() + 2.0 * r;
  meshes.push_back(
      transformed(cylinder_mesh(r, std::max(0.0, g.shaft_length_mm - inside), g.shaft_length_mm),
                  posture.T_C_M));
  // The wrist link from E to the yaw axis W, slightly thinner, overlapping both ends.
  const Eigen::Vector3d e = f.T_C_E.translation(), w = f.T_C_W.translation();
  const Eigen::Vector3d along = (w - e).norm() > 1e-6 ? Eigen::Vector3d((w - e).normalized())
                                                      : Eigen::Vector3d(-f.T_C_E.linear().col(2));
  meshes.push_back(
      transformed(cylinder_mesh(0.8 * r, -0.5, (w - e).norm() + 0.25 * r), frame_along(e, along)));
  // The jaws: jaw 1 (the larger yaw) on the +y side of its frame, jaw 2 on the −y side.
  const double t = 0.32 * r;
  meshes.push_back(transformed(jaw_mesh(g.jaw_length_mm, 0.0, t, 0.45 * r, 0.2 * r), f.T_C_J1));
  meshes.push_back(transformed(jaw_mesh(g.jaw_length_mm, -t, 0.0, 0.45 * r, 0.2 * r), f.T_C_J2));
  return meshes;
}

void LaparoscopeSequence::build_scene(Scene& scene, const Instant& instant,
                                      std::vector<LaparoscopePart>& parts) const {
  const Look* looks = assets_->looks;
  auto add = [&](int object, LaparoscopePart part) {
    if (parts.size() <= static_cast<std::size_t>(object)) parts.resize(object + 1);
    parts[static_cast<std::size_t>(object)] = part;
  };
  scene.set_ambient(options_.ambient);
  if (assets_->tissue_scene) {
    add(scene.add_scene(assets_->tissue_scene), LaparoscopePart::kTissue);
  } else {
    add(scene.add_mesh(assets_->tissue, looks[1].material), LaparoscopePart::kTissue);
  }
  auto add_instrument = [&](const std::vector<TriangleMesh>& meshes, int first_part) {
    constexpr int kOffsets[] = {0, 1, 2, 2};  // shaft, wrist, jaw, jaw
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      const auto part = static_cast<LaparoscopePart>(first_part + kOffsets[i]);
      add(scene.add_mesh(meshes[i], looks[static_cast<int>(part)].material), part);
    }
  };
  if (options_.tip_marker_radius_mm > 0.0) {
    const Eigen::Vector3d tip = instrument_frames(options_.instrument, instant.posture).tip_mm;
    add(scene.add_sphere(tip, options_.tip_marker_radius_mm, looks[6].material),
        LaparoscopePart::kMarker);
  } else {
    add_instrument(instrument_meshes(instant.posture), static_cast<int>(LaparoscopePart::kShaft));
  }
  if (instant.second) {
    add_instrument(second_instrument_meshes(*instant.second),
                   static_cast<int>(LaparoscopePart::kSecondShaft));
  }
  if (instant.fold) {
    add(scene.add_sphere(instant.fold->first, instant.fold->second, looks[5].material),
        LaparoscopePart::kOccluder);
  }
  scene.commit();
}

namespace {

/// Radiance (BGR, linear) of a hit lit by the light at the camera centre (see the header).
Eigen::Vector3f shade(const Hit& hit, const Eigen::Vector3d& direction, const Look& look,
                      double intensity, double ambient) {
  const double r2 = std::max(1e-6, hit.t * hit.t);
  const double c = std::max(0.0, -hit.normal.dot(direction));
  const double diffuse = look.material.albedo_at(hit.point) * (ambient + intensity * c / r2);
  double specular = 0.0;
  if (look.material.specular > 0.0) {
    const double mirror = std::max(0.0, 2.0 * c * c - 1.0);  // r̂ᵣ·v̂ with the light at the eye
    specular = look.material.specular * intensity * std::pow(mirror, look.material.shininess) / r2;
  }
  return look.colour * static_cast<float>(diffuse) +
         Eigen::Vector3f::Constant(static_cast<float>(specular));
}

}  // namespace

cv::Mat LaparoscopeSequence::render_radiance(const Scene& scene,
                                             const std::vector<LaparoscopePart>& parts,
                                             const Eigen::Isometry3d& T_W_C, std::size_t& rays,
                                             cv::Mat* part_out) const {
  const Eigen::Matrix3d R = T_W_C.linear();
  const Eigen::Vector3d o = T_W_C.translation();
  const int w = options_.width, h = options_.height;
  const int spp = options_.samples_per_side * options_.samples_per_side;
  const double intensity =
      options_.light * options_.light_reference_mm * options_.light_reference_mm;
  cv::Mat radiance(h, w, CV_32FC3, cv::Scalar::all(0));
  check_argument(part_out == nullptr || spp == 1, "render_radiance: parts need 1 sample/pixel");
  if (part_out != nullptr) *part_out = cv::Mat(h, w, CV_8UC1, cv::Scalar(0));
  parallel_for(0, static_cast<std::size_t>(h), resolve_thread_count(options_.threads),
               [&](std::size_t row) {
                 const std::size_t n = static_cast<std::size_t>(w) * spp;
                 std::vector<Eigen::Vector3d> origins(n, o), dirs(n);
                 std::vector<std::optional<Hit>> hits(n);
                 const Eigen::Vector3f* table = assets_->sample_dirs.data() + row * n;
                 for (std::size_t i = 0; i < n; ++i) {
                   dirs[i] = R * (table[i].allFinite() ? Eigen::Vector3d(table[i].cast<double>())
                                                       : Eigen::Vector3d(0, 0, 1));
                 }
                 scene.intersect_batch(origins, dirs, 0.0, hits);
                 auto* out = radiance.ptr<cv::Vec3f>(static_cast<int>(row));
                 for (int c = 0; c < w; ++c) {
                   Eigen::Vector3f sum = Eigen::Vector3f::Zero();
                   for (int k = 0; k < spp; ++k) {
                     const std::size_t i = static_cast<std::size_t>(c) * spp + k;
                     if (!table[i].allFinite() || !hits[i]) continue;
                     const Look& look = assets_->looks[static_cast<int>(parts[hits[i]->object])];
                     sum += shade(*hits[i], dirs[i], look, intensity, options_.ambient);
                   }
                   sum /= static_cast<float>(spp);
                   out[c] = cv::Vec3f(sum.x(), sum.y(), sum.z());
                 }
                 if (part_out == nullptr) return;
                 auto* p = part_out->ptr<std::uint8_t>(static_cast<int>(row));
                 for (int c = 0; c < w; ++c) {
                   if (table[c].allFinite() && hits[c])
                     p[c] = static_cast<std::uint8_t>(parts[hits[c]->object]);
                 }
               });
  rays += static_cast<std::size_t>(w) * h * spp;
  return radiance;
}

LaparoscopeFrame LaparoscopeSequence::render(int frame) const {
  const auto start = std::chrono::steady_clock::now();
  LaparoscopeFrame out;
  out.truth = truth(frame);
  const double t = out.truth.time_s;
  const int w = options_.width, h = options_.height;
  const int k = options_.effects.motion_blur_subframes;
  cv::Mat radiance(h, w, CV_32FC3, cv::Scalar::all(0));
  // Ground truth: what the pixel-centre rays see at mid exposure (the middle sub-frame's scene
  // when k is odd).
  Scene scene;
  std::vector<LaparoscopePart> parts;
  build_scene(scene, instant_at(t), parts);
  const Eigen::Isometry3d home = Eigen::Isometry3d::Identity();
  // One sample per pixel: the middle sub-frame's rays are the pixel-centre rays.
  const bool shared = options_.samples_per_side == 1 && k % 2 == 1;
  for (int s = 0; s < k; ++s) {
    if (2 * s + 1 == k) {
      radiance += render_radiance(scene, parts, home, out.rays, shared ? &out.parts : nullptr) /
                  static_cast<double>(k);
      continue;
    }
    const double ts = t + ((s + 0.5) / k - 0.5) * options_.effects.shutter / options_.fps;
    Scene sub;
    std::vector<LaparoscopePart> sub_parts;
    build_scene(sub, instant_at(ts), sub_parts);
    radiance += render_radiance(sub, sub_parts, home, out.rays) / static_cast<double>(k);
  }
  if (!shared) {
    out.parts = part_image(scene, parts, home);
    out.rays += static_cast<std::size_t>(w) * h;
  }
  finish_frame(out, radiance, t, frame, start);
  return out;
}

LaparoscopeFrame LaparoscopeSequence::render_view(const LaparoscopeView& view) const {
  check_argument(std::isfinite(view.time_s) && view.time_s >= 0.0 && view.time_s < 1e7,
                 "LaparoscopeSequence::render_view: time_s must be in [0, 1e7) s");
  auto finite = [](const InstrumentPosture& p) {
    return p.T_C_M.matrix().allFinite() && std::isfinite(p.roll_rad) &&
           std::isfinite(p.pitch_rad) && std::isfinite(p.jaw1_rad) && std::isfinite(p.jaw2_rad);
  };
  check_argument(view.T_W_C.matrix().allFinite() && finite(view.posture) &&
                     (!view.second || finite(*view.second)),
                 "LaparoscopeSequence::render_view: pose and postures must be finite");
  check_argument(
      !view.occluder || (view.occluder->first.allFinite() && view.occluder->second > 0.0 &&
                         view.occluder->second < 1e4),
      "LaparoscopeSequence::render_view: occluder must be finite, radius in (0, 1e4) mm");
  const auto start = std::chrono::steady_clock::now();
  LaparoscopeFrame out;
  const Instant instant{view.posture, view.occluder, view.second};
  out.truth = truth_of(view.time_s, instant, view.T_W_C.inverse());
  Scene scene;
  std::vector<LaparoscopePart> parts;
  build_scene(scene, instant, parts);
  // One sample per pixel: its rays are the pixel-centre rays.
  const bool shared = options_.samples_per_side == 1;
  cv::Mat radiance =
      render_radiance(scene, parts, view.T_W_C, out.rays, shared ? &out.parts : nullptr);
  if (!shared) {
    out.parts = part_image(scene, parts, view.T_W_C);
    out.rays += static_cast<std::size_t>(options_.width) * options_.height;
  }
  finish_frame(out, radiance, view.time_s,
               static_cast<int>(std::lround(view.time_s * options_.fps)), start);
  return out;
}

void LaparoscopeSequence::finish_frame(LaparoscopeFrame& out, cv::Mat& radiance, double time_s,
                                       int noise_frame,
                                       std::chrono::steady_clock::time_point start) const {
  out.mask = part_mask(out.parts, LaparoscopePart::kShaft, LaparoscopePart::kJaw);
  out.second_mask =
      part_mask(out.parts, LaparoscopePart::kSecondShaft, LaparoscopePart::kSecondJaw);
  if (options_.effects.smoke > 0.0) apply_smoke(radiance, time_s);
  out.image = sensor(radiance, noise_frame);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

cv::Mat LaparoscopeSequence::part_image(const Scene& scene,
                                        const std::vector<LaparoscopePart>& parts,
                                        const Eigen::Isometry3d& T_W_C) const {
  const int w = options_.width, h = options_.height;
  const Eigen::Matrix3d R = T_W_C.linear();
  cv::Mat out(h, w, CV_8UC1, cv::Scalar(0));
  parallel_for(0, static_cast<std::size_t>(h), resolve_thread_count(options_.threads),
               [&](std::size_t row) {
                 std::vector<Eigen::Vector3d> origins(w, T_W_C.translation()), dirs(w);
                 std::vector<std::optional<Hit>> hits(w);
                 const Eigen::Vector3d* table = assets_->centre_dirs.data() + row * w;
                 for (int c = 0; c < w; ++c)
                   dirs[c] = R * (table[c].allFinite() ? table[c] : Eigen::Vector3d(0, 0, 1));
                 scene.intersect_batch(origins, dirs, 0.0, hits);
                 auto* p = out.ptr<std::uint8_t>(static_cast<int>(row));
                 for (int c = 0; c < w; ++c) {
                   if (table[c].allFinite() && hits[c])
                     p[c] = static_cast<std::uint8_t>(parts[hits[c]->object]);
                 }
               });
  return out;
}

void LaparoscopeSequence::apply_smoke(cv::Mat& radiance, double t) const {
  // Screen-space haze: a low-frequency density drifting across the view, breathing in time.
  const double level = options_.effects.smoke * (0.65 + 0.35 * std::sin(2.0 * kPi * t / 4.0));
  const int ox = static_cast<int>(std::fmod(9.0 * t * options_.fps, radiance.cols));
  const int oy = static_cast<int>(std::fmod(4.0 * t * options_.fps, radiance.rows));
  const cv::Vec3f haze(0.62f, 0.64f, 0.66f);
  for (int r = 0; r < radiance.rows; ++r) {
    auto* p = radiance.ptr<cv::Vec3f>(r);
    const float* d = assets_->haze.ptr<float>(r + oy) + ox;
    for (int c = 0; c < radiance.cols; ++c) {
      const float a = static_cast<float>(level * (0.3 + 0.7 * d[c]));
      p[c] = (1.0f - a) * p[c] + a * haze;
    }
  }
}

namespace {

/// The engine outputs Random::normal() consumes, drawn in its order: per Box–Muller pair the u1
/// draw (redrawn while it is 0) and the u2 draw.
std::vector<std::uint64_t> box_muller_bits(Random& random, std::size_t values) {
  std::vector<std::uint64_t> bits((values + 1) / 2 * 2);
  for (std::size_t j = 0; j < bits.size(); j += 2) {
    do {
      bits[j] = random.bits();
    } while ((bits[j] >> 11) == 0);  // Random::uniform() would be 0
    bits[j + 1] = random.bits();
  }
  return bits;
}

/// Random::uniform() of an engine output.
double uniform_of(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace

cv::Mat LaparoscopeSequence::sensor(const cv::Mat& radiance, int frame) const {
  // Gamma, noise and quantisation, rows in parallel. The noise is the sequence the serial
  // Random::normal() gives (value k: cos of Box–Muller pair k/2 when k is even, sin when odd,
  // in pixel then channel order): the serial engine draws are cheap, the transcendentals are
  // spread over the threads; the bytes do not depend on the thread count.
  const int cols = radiance.cols;
  const std::size_t row_values = static_cast<std::size_t>(cols) * 3;
  const bool noisy = options_.noise_sigma > 0.0;  // σ = 0 adds exact zeros: skip the draws
  Random noise(options_.seed * 0x94D049BB133111EBULL + static_cast<std::uint64_t>(frame) + 17);
  const std::vector<std::uint64_t> bits =
      noisy ? box_muller_bits(noise, row_values * radiance.rows) : std::vector<std::uint64_t>{};
  cv::Mat image(radiance.rows, cols, CV_8UC3);
  parallel_for(
      0, static_cast<std::size_t>(radiance.rows), resolve_thread_count(options_.threads),
      [&](std::size_t r) {
        const float* p = radiance.ptr<float>(static_cast<int>(r));
        std::uint8_t* q = image.ptr<std::uint8_t>(static_cast<int>(r));
        double radius = 0.0;
        for (std::size_t i = 0; i < row_values; ++i) {
          double n = 0.0;
          if (noisy) {
            const std::size_t k = r * row_values + i, j = k & ~std::size_t{1};
            if ((k & 1) == 0 || i == 0) radius = std::sqrt(-2.0 * std::log(uniform_of(bits[j])));
            const double angle = 2.0 * std::numbers::pi * uniform_of(bits[j + 1]);
            n = (k & 1) == 0 ? radius * std::cos(angle) : radius * std::sin(angle);
          }
          const double v =
              std::pow(std::clamp(static_cast<double>(p[i]), 0.0, 1.0), 1.0 / kGamma) * 255.0 +
              options_.noise_sigma * n;
          q[i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
        }
      },
      8);
  return image;
}

LaparoscopeTruth LaparoscopeSequence::make_truth(double t) const {
  return truth_of(t, instant_at(t), Eigen::Isometry3d::Identity());
}

LaparoscopeTruth LaparoscopeSequence::truth_of(double t, const Instant& instant,
                                               const Eigen::Isometry3d& T_C_W) const {
  LaparoscopeTruth out;
  out.time_s = t;
  out.posture = instant.posture;
  out.posture.T_C_M = T_C_W * instant.posture.T_C_M;
  out.predicted_posture = out.posture;
  out.predicted_posture.T_C_M = T_error_ * out.posture.T_C_M;
  const InstrumentFrames f = instrument_frames(options_.instrument, out.posture);
  const InstrumentFrames p = instrument_frames(options_.instrument, out.predicted_posture);
  out.tip_mm = f.tip_mm;
  out.distal_end_mm = f.T_C_E.translation();
  out.direction = -f.T_C_E.linear().col(2);
  out.predicted_tip_mm = p.tip_mm;
  out.predicted_distal_end_mm = p.T_C_E.translation();
  out.predicted_direction = -p.T_C_E.linear().col(2);
  out.clasper_rad = std::abs(out.posture.jaw1_rad - out.posture.jaw2_rad);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto project = [&](const Eigen::Vector3d& x) {
    return camera_.project(x).value_or(Eigen::Vector2d(nan, nan));
  };
  auto ideal = [&](const Eigen::Vector3d& x) {
    return x.z() > 0 ? camera_.ideal_pixel(x.head<2>() / x.z()) : Eigen::Vector2d(nan, nan);
  };
  out.tip_px = project(out.tip_mm);
  out.shaft_end_px = project(out.distal_end_mm);
  out.tip_ideal_px = ideal(out.tip_mm);
  out.shaft_end_ideal_px = ideal(out.distal_end_mm);
  const Eigen::Vector2d up =
      ideal(out.distal_end_mm + 10.0 * out.direction) - out.shaft_end_ideal_px;
  out.rotation_ideal_rad = std::atan2(up.y(), up.x());
  if (instant.fold) {
    // The tip is hidden when the segment eye → tip passes through the fold.
    const Eigen::Vector3d c = T_C_W * instant.fold->first;
    const double s = std::clamp(c.dot(out.tip_mm) / out.tip_mm.squaredNorm(), 0.0, 1.0);
    out.occluded = (c - s * out.tip_mm).norm() < instant.fold->second;
  }
  if (instant.second) {
    out.second_posture = *instant.second;
    out.second_posture->T_C_M = T_C_W * instant.second->T_C_M;
    // The tip is hidden when the segment eye → tip meets the second instrument's meshes.
    Scene second;
    for (const TriangleMesh& mesh : meshes_of(*out.second_posture, T_C_W * second_trocar()))
      second.add_mesh(mesh);
    second.commit();
    const double distance = out.tip_mm.norm();
    out.occluded_by_instrument =
        second.occluded(Eigen::Vector3d::Zero(), out.tip_mm / distance, 0.0, distance);
    out.occluded = out.occluded || out.occluded_by_instrument;
  }
  out.visible = !out.occluded && out.tip_px.allFinite() && out.shaft_end_px.allFinite() &&
                camera_.contains(out.tip_px) && camera_.contains(out.shaft_end_px);
  return out;
}

namespace {
/// [first, last) runs of the frames where `hidden` holds.
template <typename Hidden>
std::vector<std::pair<int, int>> runs(const std::vector<LaparoscopeTruth>& truth, Hidden hidden) {
  std::vector<std::pair<int, int>> out;
  for (int i = 0; i < static_cast<int>(truth.size()); ++i) {
    if (!hidden(truth[static_cast<std::size_t>(i)])) continue;
    if (!out.empty() && out.back().second == i) {
      out.back().second = i + 1;
    } else {
      out.emplace_back(i, i + 1);
    }
  }
  return out;
}
}  // namespace

std::vector<std::pair<int, int>> LaparoscopeSequence::occluded_intervals() const {
  return runs(truth_, [](const LaparoscopeTruth& t) { return t.occluded; });
}

std::vector<std::pair<int, int>> LaparoscopeSequence::crossing_intervals() const {
  return runs(truth_, [](const LaparoscopeTruth& t) { return t.occluded_by_instrument; });
}

}  // namespace onlinesurg::sim

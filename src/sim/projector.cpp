#include "onlinesurg/sim/projector.hpp"

#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::sim {

double ProjectorPlacement::level_intensity(int level) {
  check_argument(level == 1 || level == 2, "brightness level must be 1 or 2, got ", level);
  return level == 1 ? 80.0 : 20.0;
}

Eigen::Isometry3d ProjectorPlacement::T_projector_world() const {
  constexpr double kDeg = std::numbers::pi / 180.0;
  // Orientation of the projector in the world: aim (tilts), then rotate about the own axis.
  const Eigen::Matrix3d R_world_projector =
      (Eigen::AngleAxisd(tilt_y_deg * kDeg, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(tilt_x_deg * kDeg, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(rotation_deg * kDeg, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  Eigen::Isometry3d T_world_projector = Eigen::Isometry3d::Identity();
  T_world_projector.linear() = R_world_projector;
  T_world_projector.translation() = position_mm;
  return T_world_projector.inverse();
}

bool ProjectorPlacement::is_valid(std::string* why) const {
  if (!position_mm.allFinite()) return invalid(why, "projector position must be finite");
  if (!std::isfinite(rotation_deg) || !std::isfinite(tilt_x_deg) || !std::isfinite(tilt_y_deg)) {
    return invalid(why, "projector angles must be finite");
  }
  if (!(intensity >= 0.0 && std::isfinite(intensity))) {
    return invalid(why, detail::concat("projector intensity must be >= 0, got ", intensity));
  }
  return true;
}

Projector::Projector(const camera::PinholeCamera& lens, const cv::Mat& pattern,
                     const ProjectorPlacement& placement)
    : lens_(lens), placement_(placement) {
  check_options(placement, "ProjectorPlacement");
  check_argument(!pattern.empty(), "Projector: the pattern is empty");
  check_argument(pattern.type() == CV_8UC1,
                 "Projector: the pattern must be CV_8UC1 (one pixel per cell), got type ",
                 pattern.type());
  check_argument(pattern.cols == lens.width() && pattern.rows == lens.height(),
                 "Projector: pattern ", pattern.cols, "x", pattern.rows,
                 " does not match the lens resolution ", lens.width(), "x", lens.height());
  pattern_ = pattern.clone();
  T_projector_world_ = placement.T_projector_world();
  position_ = placement.position_mm;
}

Projector Projector::with_camera_lens(const camera::PinholeCamera& camera_lens,
                                      const cv::Mat& pattern, const ProjectorPlacement& placement) {
  check_argument(!pattern.empty(), "Projector: the pattern is empty");
  return Projector(camera_lens.resized(pattern.cols, pattern.rows), pattern, placement);
}

std::optional<PatternSample> Projector::sample(const Eigen::Vector3d& point_world) const {
  const Eigen::Vector3d l =
      T_projector_world_ * point_world;  // s − light.position, projector frame
  if (!(l.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d x(l.x() / l.z(), l.y() / l.z());  // projectToPlane, (3.34)-(3.35) next
  PatternSample s;
  s.pixel = lens_.normalized_to_pixel(x);
  if (!lens_.contains(s.pixel)) return std::nullopt;
  s.col = std::min(static_cast<int>(std::floor(s.pixel.x() + 0.5)), pattern_.cols - 1);
  s.row = std::min(static_cast<int>(std::floor(s.pixel.y() + 0.5)), pattern_.rows - 1);
  s.attenuation = pattern_.at<std::uint8_t>(s.row, s.col) / 255.0;
  return s;
}

double Projector::point_light(const Eigen::Vector3d& point_world,
                              const Eigen::Vector3d& normal) const {
  const Eigen::Vector3d to_light = position_ - point_world;
  const double d2 = to_light.squaredNorm();
  if (!(d2 > 0.0)) return 0.0;
  const double cosine = normal.dot(to_light) / std::sqrt(d2);
  return cosine > 0.0 ? placement_.intensity * cosine / d2 : 0.0;
}

cv::Mat random_binary_pattern(int rows, int cols, std::uint64_t seed, double fill) {
  check_argument(rows > 0 && cols > 0, "random_binary_pattern: size must be positive, got ", cols,
                 "x", rows);
  check_argument(fill >= 0.0 && fill <= 1.0, "random_binary_pattern: fill must be in [0, 1], got ",
                 fill);
  Random random(seed);
  cv::Mat pattern(rows, cols, CV_8UC1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c)
      pattern.at<std::uint8_t>(r, c) = random.uniform() < fill ? 255 : 0;
  }
  return pattern;
}

}  // namespace onlinesurg::sim

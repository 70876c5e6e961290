#include "onlinesurg/sim/rig.hpp"

#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::sim {

camera::StereoRig naneye_stereo_rig() {
  const camera::Intrinsics K{216.0, 216.0, 124.5, 124.5, 0.0};
  const camera::Distortion D{-0.45, 0.18, 0.0006, -0.0004, -0.02};
  camera::StereoRig rig{camera::PinholeCamera(250, 250, K, D),
                        camera::PinholeCamera(250, 250, K, D), Eigen::Isometry3d::Identity()};
  rig.T_right_left.translation() = Eigen::Vector3d(-1.2, 0.0, 0.0);
  return rig;
}

double Rectification::disparity(const Eigen::Vector3d& point_left) const {
  const double z = R_rect_left.row(2).dot(point_left);
  if (!(z > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return focal_px * baseline_mm / z;
}

Eigen::Matrix<double, 3, 4> Rectification::P1() const {
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
  P << focal_px, 0, cx, 0, 0, focal_px, cy, 0, 0, 0, 1, 0;
  return P;
}

Eigen::Matrix<double, 3, 4> Rectification::P2() const {
  Eigen::Matrix<double, 3, 4> P = P1();
  P(0, 3) = -focal_px * baseline_mm;
  return P;
}

Eigen::Matrix4d Rectification::Q() const {
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q << 1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, focal_px, 0, 0, 1.0 / baseline_mm, 0;
  return Q;
}

Rectification rectification(const camera::StereoRig& rig) {
  const Eigen::Matrix3d R = rig.T_right_left.linear();
  const Eigen::Vector3d centre_right =
      -R.transpose() * rig.T_right_left.translation();  // in the left frame
  const double b = centre_right.norm();
  check_argument(b > 1e-9, "rectification: the baseline must not be zero");
  const Eigen::Vector3d e1 = centre_right / b;
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitZ().cross(e1);
  check_argument(e2.norm() > 1e-6, "rectification: the baseline is along the optical axis");
  e2.normalize();
  const Eigen::Vector3d e3 = e1.cross(e2);
  Rectification r;
  r.R_rect_left.row(0) = e1.transpose();
  r.R_rect_left.row(1) = e2.transpose();
  r.R_rect_left.row(2) = e3.transpose();
  r.R_rect_right = r.R_rect_left * R.transpose();
  r.focal_px = rig.left.intrinsics().fx;
  r.cx = rig.left.intrinsics().cx;
  r.cy = rig.left.intrinsics().cy;
  r.baseline_mm = b;
  r.width = rig.left.width();
  r.height = rig.left.height();
  return r;
}

bool CalibrationPerturbation::is_valid(std::string* why) const {
  for (const double s : {focal_px, principal_px, distortion, rotation_rad, translation_mm}) {
    if (!(s >= 0.0 && std::isfinite(s))) {
      return invalid(
          why, detail::concat("perturbation standard deviations must be >= 0 and finite, got ", s));
    }
  }
  return true;
}

namespace {
camera::PinholeCamera perturb_camera(const camera::PinholeCamera& cam,
                                     const CalibrationPerturbation& p, Random& random) {
  camera::Intrinsics K = cam.intrinsics();
  K.fx += random.normal(0.0, p.focal_px);
  K.fy += random.normal(0.0, p.focal_px);
  K.cx += random.normal(0.0, p.principal_px);
  K.cy += random.normal(0.0, p.principal_px);
  std::array<double, 5> c = cam.distortion().coefficients();
  for (double& v : c) v += random.normal(0.0, p.distortion);
  check_argument(K.fx > 0 && K.fy > 0,
                 "perturb_calibration: the focal perturbation made a focal length <= 0");
  return camera::PinholeCamera(cam.width(), cam.height(), K,
                               camera::Distortion::from_coefficients(c));
}
}  // namespace

camera::StereoRig perturb_calibration(const camera::StereoRig& rig,
                                      const CalibrationPerturbation& perturbation) {
  check_options(perturbation, "CalibrationPerturbation");
  Random random(perturbation.seed);
  camera::StereoRig out{perturb_camera(rig.left, perturbation, random),
                        perturb_camera(rig.right, perturbation, random), rig.T_right_left};
  Eigen::Vector3d rotation_vector;
  for (int i = 0; i < 3; ++i) rotation_vector[i] = random.normal(0.0, perturbation.rotation_rad);
  Eigen::Vector3d dt;
  for (int i = 0; i < 3; ++i) dt[i] = random.normal(0.0, perturbation.translation_mm);
  const double angle = rotation_vector.norm();
  const Eigen::Matrix3d dR =
      angle > 0.0 ? Eigen::AngleAxisd(angle, rotation_vector / angle).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
  out.T_right_left.linear() = dR * rig.T_right_left.linear();
  out.T_right_left.translation() = rig.T_right_left.translation() + dt;
  return out;
}

}  // namespace onlinesurg::sim

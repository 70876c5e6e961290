#pragma once
/// The planar shaft model s = [tx, ty, hx, hy, θ] (3.6) and the kinematic prediction that feeds it
/// through the three virtual shaft points (3.2)-(3.5).
///
/// Conventions (image pixels, OpenCV centre convention, x right, y down):
/// - (tx, ty): distal end of the shaft, the centre of the transition to the functional part;
/// - θ: direction of the shaft axis from the distal end towards the trocar, a = (cos θ, sin θ);
/// - hx: half width of the shaft; hy: length of the model along the axis (to virtual point k3).
/// The side direction is n = (−sin θ, cos θ); the two long edges are t + u·a ± hx·n, u ∈ [0, hy].

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "onlinesurg/camera/pinhole_camera.hpp"

namespace onlinesurg::tracking {

/// The model pose s of (3.6).
struct ShaftState {
  double tx = 0.0;     ///< px, distal end x
  double ty = 0.0;     ///< px, distal end y
  double hx = 10.0;    ///< px, half width of the shaft, > 0
  double hy = 100.0;   ///< px, model length along the axis, > 0
  double theta = 0.0;  ///< rad, axis direction from the distal end towards the trocar
  /// 1/px, default 0 (parallel edges); the perspective taper: the half width u px up the axis
  /// from the distal end is hx·(1 + taper·u). A cylinder's silhouette lines are straight, so its
  /// projected width is affine in u; > 0 when the shaft comes towards the camera. Estimated by
  /// the CCD fit (CcdOptions::estimate_taper); not part of vector() (the Kalman state).
  double taper = 0.0;

  using Vector = Eigen::Matrix<double, 5, 1>;
  [[nodiscard]] Vector vector() const { return (Vector() << tx, ty, hx, hy, theta).finished(); }
  /// The state of a 5-vector, taper 0.
  [[nodiscard]] static ShaftState from_vector(const Vector& v) {
    ShaftState s;
    s.tx = v[0];
    s.ty = v[1];
    s.hx = v[2];
    s.hy = v[3];
    s.theta = v[4];
    s.taper = 0.0;
    return s;
  }
  /// Half width u px up the axis from the distal end, hx·(1 + taper·u).
  [[nodiscard]] double half_width(double u) const { return hx * (1.0 + taper * u); }
  [[nodiscard]] Eigen::Vector2d end() const { return {tx, ty}; }
  [[nodiscard]] Eigen::Vector2d axis() const;  ///< a = (cos θ, sin θ)
  [[nodiscard]] Eigen::Vector2d side() const;  ///< n = (−sin θ, cos θ)
  [[nodiscard]] bool finite() const;
};

/// θ wrapped into (−π, π].
[[nodiscard]] double wrap_angle(double angle);

/// The kinematic prediction of one frame in the image: the three virtual shaft points of (3.5)
/// (k1, k2 the distal corners of the shaft, k3 on the axis further up), the projected tip of the
/// functional part f_e, and the Cartesian position of the distal end (the octree key).
/// This is the interface between the robot's forward kinematics and the tracker.
struct KinematicPrediction {
  double time_s = 0.0;                                    ///< s, strictly increasing per frame
  Eigen::Vector2d k1 = Eigen::Vector2d::Zero();           ///< px, distal corner on the +n side
  Eigen::Vector2d k2 = Eigen::Vector2d::Zero();           ///< px, distal corner on the −n side
  Eigen::Vector2d k3 = Eigen::Vector2d::Zero();           ///< px, on the axis, above k1 and k2
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();          ///< px, (g ∘ f_e)(q) of (3.30)
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  ///< mm, distal end in the camera frame

  [[nodiscard]] bool finite() const;
};

/// The predicted shaft in the camera frame, what forward kinematics (3.3) delivers.
struct ShaftAxis {
  Eigen::Vector3d distal_end_mm = {0, 0, 100};  ///< mm, centre of the distal end of the shaft
  Eigen::Vector3d direction = {0, -1, 0};       ///< unit, from the distal end towards the trocar
  double radius_mm = 4.0;                       ///< mm, > 0
  double model_length_mm = 60.0;                ///< mm, distance of k3 from the distal end, > 0
  Eigen::Vector3d tip_mm = {0, 0, 100};         ///< mm, centre of the functional part (jaws)
};

/// The three virtual points of an axis projected with camera g (3.4)-(3.5) (the camera's
/// distortion is the optional remap). nullopt when a point lies behind the camera or the input
/// is not finite. Throws InvalidArgument for radius ≤ 0 or a zero direction.
[[nodiscard]] std::optional<KinematicPrediction> project_axis(const ShaftAxis& axis,
                                                              const camera::PinholeCamera& camera,
                                                              double time_s);

/// The predicted state s̃ from the virtual points: t = (k1+k2)/2, hx = |k1−k2|/2, hy = |k3−t|,
/// θ = atan2(k3 − t).
[[nodiscard]] ShaftState state_from_prediction(const KinematicPrediction& prediction);

/// Fraction of the model's first `length_px` along the axis (clipped to hy) whose centre line lies
/// inside the image; 0 when the distal end region is out of view.
[[nodiscard]] double visible_fraction(const ShaftState& s, int width, int height, double length_px);

}  // namespace onlinesurg::tracking

#include "onlinesurg/control/handeye.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <array>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/io/yaml.hpp"

namespace onlinesurg::control {

const char* to_string(HandEyeMethod method) {
  return enum_name(method, {"ceres", "tsai", "park", "horaud", "andreff", "daniilidis"});
}

bool HandEyeOptions::is_valid(std::string* why) const {
  if (!(target_size > 0.0 && std::isfinite(target_size)))
    return invalid(why, "target_size must be > 0");
  if (max_iterations < 1) return invalid(why, "max_iterations must be >= 1");
  if (max_stations < 3 || max_stations > 100000)
    return invalid(why, detail::concat("max_stations must be in [3, 100000], got ", max_stations));
  if (!(camera_rotation_sigma > 0.0 && std::isfinite(camera_rotation_sigma) &&
        camera_translation_sigma > 0.0 && std::isfinite(camera_translation_sigma))) {
    return invalid(why, "camera sigmas must be > 0");
  }
  if (!(robot_rotation_sigma >= 0.0 && std::isfinite(robot_rotation_sigma) &&
        robot_translation_sigma >= 0.0 && std::isfinite(robot_translation_sigma))) {
    return invalid(why, "robot sigmas must be >= 0");
  }
  if ((robot_rotation_sigma == 0.0) != (robot_translation_sigma == 0.0))
    return invalid(why, "robot sigmas must be both zero or both > 0");
  return true;
}

PoseError pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd d(a.linear().transpose() * b.linear());
  return {std::abs(d.angle()), (a.translation() - b.translation()).norm()};
}

namespace {

cv::HandEyeCalibrationMethod cv_method(HandEyeMethod m) {
  switch (m) {
    case HandEyeMethod::kTsai:
      return cv::CALIB_HAND_EYE_TSAI;
    case HandEyeMethod::kHoraud:
      return cv::CALIB_HAND_EYE_HORAUD;
    case HandEyeMethod::kAndreff:
      return cv::CALIB_HAND_EYE_ANDREFF;
    case HandEyeMethod::kDaniilidis:
      return cv::CALIB_HAND_EYE_DANIILIDIS;
    default:
      return cv::CALIB_HAND_EYE_PARK;
  }
}

Eigen::Isometry3d opencv_hand_eye(const HandEyeData& data, HandEyeMethod method) {
  std::vector<cv::Mat> Rg, tg, Rc, tc;
  for (std::size_t i = 0; i < data.T_base_gripper.size(); ++i) {
    cv::Mat R, t;  // fresh headers per pose: eigen2cv writes into an existing buffer
    cv::eigen2cv(Eigen::Matrix3d(data.T_base_gripper[i].linear()), R);
    cv::eigen2cv(Eigen::Vector3d(data.T_base_gripper[i].translation()), t);
    Rg.push_back(R);
    tg.push_back(t);
    R = cv::Mat();
    t = cv::Mat();
    cv::eigen2cv(Eigen::Matrix3d(data.T_cam_target[i].linear()), R);
    cv::eigen2cv(Eigen::Vector3d(data.T_cam_target[i].translation()), t);
    Rc.push_back(R);
    tc.push_back(t);
  }
  cv::Mat R, t;
  cv::calibrateHandEye(Rg, tg, Rc, tc, R, t, cv_method(method));
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(t, te);
  // Re-orthonormalise (some methods return slightly non-orthogonal matrices).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Re, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return make_transform(svd.matrixU() * svd.matrixV().transpose(), te);
}

/// Mean of the per-station estimates Y_i = B_i X A_i (chordal mean of the rotations).
Eigen::Isometry3d mean_target(const HandEyeData& data, const Eigen::Isometry3d& X) {
  Eigen::Matrix3d Rsum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < data.T_base_gripper.size(); ++i) {
    const Eigen::Isometry3d Y = data.T_base_gripper[i] * X * data.T_cam_target[i];
    Rsum += Y.linear();
    tsum += Y.translation();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rsum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  return make_transform(R, tsum / static_cast<double>(data.T_base_gripper.size()));
}

template <typename T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;

/// Rigid transform (R, t) from [angle-axis; t].
template <typename T>
void pose_from_params(const T* p, M3<T>& R, V3<T>& t) {
  T r[9];
  ceres::AngleAxisToRotationMatrix(p, r);  // column-major
  R = Eigen::Map<const M3<T>>(r);
  t = V3<T>(p[3], p[4], p[5]);
}

/// W log(R, t): core's se(3) logarithm [v; ω] of (R, t), v weighted by wt and ω by wr.
template <typename T>
void weighted_log(const M3<T>& R, const V3<T>& t, double wt, double wr, T* residual) {
  const Vector6<T> xi = log_se3<T>(make_transform<T>(R, t));
  for (int k = 0; k < 3; ++k) {
    residual[k] = T(wt) * xi(k);
    residual[3 + k] = T(wr) * xi(3 + k);
  }
}

/// Camera-noise-only residual of one station: N_i = A_i Y⁻¹ B_i X equals the camera noise
/// exp(ε_i) exactly (identity for perfect data); residual W_c log N_i.
struct StationResidual {
  StationResidual(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double wt, double wr)
      : A_(A), B_(B), wt_(wt), wr_(wr) {}
  template <typename T>
  bool operator()(const T* x, const T* y, T* residual) const {
    M3<T> Rx, Ry;
    V3<T> tx, ty;
    pose_from_params(x, Rx, tx);
    pose_from_params(y, Ry, ty);
    const M3<T> Ra = A_.linear().cast<T>(), Rb = B_.linear().cast<T>();
    const V3<T> ta = A_.translation().cast<T>(), tb = B_.translation().cast<T>();
    const M3<T> Ryi = Ry.transpose();  // N = A · Y⁻¹ · B · X
    const V3<T> tyi = -(Ryi * ty);
    const M3<T> R1 = Ra * Ryi;
    const V3<T> t1 = Ra * tyi + ta;
    const M3<T> R2 = R1 * Rb;
    const V3<T> t2 = R1 * tb + t1;
    weighted_log<T>(R2 * Rx, R2 * tx + t2, wt_, wr_, residual);
    return true;
  }
  Eigen::Isometry3d A_, B_;
  double wt_, wr_;
};

/// Robot-pose residual of one station with the latent true camera pose Ā_i = exp(−δ_i)·A_i
/// (δ_i = the camera noise, its prior is W_c δ_i): B̄_i⁻¹ B_i = X Ā_i Y⁻¹ B_i = exp(φ_i), residual
/// W_r log(X Ā_i Y⁻¹ B_i).
struct RobotResidual {
  RobotResidual(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double wt, double wr)
      : A_(A), B_(B), wt_(wt), wr_(wr) {}
  template <typename T>
  bool operator()(const T* x, const T* y, const T* delta, T* residual) const {
    M3<T> Rx, Ry;
    V3<T> tx, ty;
    pose_from_params(x, Rx, tx);
    pose_from_params(y, Ry, ty);
    // exp(−δ), core's se(3) exponential
    const Isometry3<T> E = exp_se3<T>(-Eigen::Map<const Vector6<T>>(delta));
    const M3<T> Re = E.linear();
    const V3<T> te = E.translation();
    // Ā = exp(−δ) A
    const M3<T> Rc = Re * A_.linear().cast<T>();
    const V3<T> tc = Re * A_.translation().cast<T>() + te;
    // X Ā Y⁻¹ B
    const M3<T> Ryi = Ry.transpose();
    const V3<T> tyi = -(Ryi * ty);
    const M3<T> R1 = Rx * Rc;
    const V3<T> t1 = Rx * tc + tx;
    const M3<T> R2 = R1 * Ryi;
    const V3<T> t2 = R1 * tyi + t1;
    const M3<T> Rb = B_.linear().cast<T>();
    const V3<T> tb = B_.translation().cast<T>();
    weighted_log<T>(R2 * Rb, R2 * tb + t2, wt_, wr_, residual);
    return true;
  }
  Eigen::Isometry3d A_, B_;
  double wt_, wr_;
};

/// Prior of the camera noise δ_i: W_c δ_i.
struct CameraPrior {
  CameraPrior(double wt, double wr) : wt_(wt), wr_(wr) {}
  template <typename T>
  bool operator()(const T* delta, T* residual) const {
    for (int k = 0; k < 3; ++k) {
      residual[k] = T(wt_) * delta[k];
      residual[3 + k] = T(wr_) * delta[3 + k];
    }
    return true;
  }
  double wt_, wr_;
};

/// Camera-only ML cost of X (Y = mean_target(X)): used to choose the closed-form seed.
double camera_cost(const HandEyeData& data, const Eigen::Isometry3d& X, const Eigen::Isometry3d& Y,
                   const HandEyeOptions& o) {
  double cost = 0;
  for (std::size_t i = 0; i < data.T_base_gripper.size(); ++i) {
    const Vector6d xi = log_se3(data.T_cam_target[i] * Y.inverse() * data.T_base_gripper[i] * X);
    cost += xi.head<3>().squaredNorm() / (o.camera_translation_sigma * o.camera_translation_sigma) +
            xi.tail<3>().squaredNorm() / (o.camera_rotation_sigma * o.camera_rotation_sigma);
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

void to_params(const Eigen::Isometry3d& T, double* p) {
  const Eigen::Vector3d r = rodrigues_from_rotation(T.linear());
  for (int k = 0; k < 3; ++k) p[k] = r(k), p[3 + k] = T.translation()(k);
}
Eigen::Isometry3d from_params(const double* p) {
  return make_transform(rotation_from_rodrigues(Eigen::Vector3d(p[0], p[1], p[2])),
                        Eigen::Vector3d(p[3], p[4], p[5]));
}

std::array<Eigen::Vector3d, 4> target_points(double size) {
  return {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(size, 0, 0), Eigen::Vector3d(0, size, 0),
          Eigen::Vector3d(size, size, 0)};
}

double rms_residual(const HandEyeData& data, const Eigen::Isometry3d& X, const Eigen::Isometry3d& Y,
                    double size) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < data.T_base_gripper.size(); ++i) {
    for (const Eigen::Vector3d& p : target_points(size)) {
      sum += (Y * p - data.T_base_gripper[i] * X * data.T_cam_target[i] * p).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(sum / static_cast<double>(n));
}

/// Empty when `T` is a rigid transform of sane size, else what is wrong with it.
std::string rigid_transform_problem(const Eigen::Matrix4d& T) {
  if (!T.allFinite()) return "holds NaN/Inf";
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    return "bottom row is not 0 0 0 1";
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0)
    return "rotation is not orthonormal with det +1";
  if (T.topRightCorner<3, 1>().cwiseAbs().maxCoeff() > kMaxHandEyeTranslationMm)
    return detail::concat(
        "translation exceeds kMaxHandEyeTranslationMm = ", kMaxHandEyeTranslationMm, " mm");
  return {};
}

/// Whether two robot motions (relative to station 0) rotate about different axes.
bool has_two_rotation_axes(const std::vector<Eigen::Isometry3d>& T_base_gripper) {
  std::vector<Eigen::Vector3d> axes;
  const Eigen::Matrix3d R0t = T_base_gripper.front().linear().transpose();
  for (std::size_t i = 1; i < T_base_gripper.size(); ++i) {
    const Eigen::AngleAxisd motion(R0t * T_base_gripper[i].linear());
    if (std::abs(motion.angle()) < kMinHandEyeRotationRad) continue;
    for (const Eigen::Vector3d& a : axes)
      if (a.cross(motion.axis()).norm() > kMinHandEyeRotationRad) return true;
    axes.push_back(motion.axis());
  }
  return false;
}

}  // namespace

void check_hand_eye_data(const HandEyeData& data, const HandEyeOptions& options) {
  check_argument(data.T_base_gripper.size() == data.T_cam_target.size(),
                 "hand-eye data: ", data.T_base_gripper.size(), " robot poses but ",
                 data.T_cam_target.size(), " camera poses");
  const std::size_t n = data.T_base_gripper.size();
  check_argument(n >= 3, "hand-eye data: needs >= 3 stations, got ", n);
  check_argument(
      n <= static_cast<std::size_t>(options.max_stations), "hand-eye data: ", n,
      " stations exceed the limit HandEyeOptions::max_stations = ", options.max_stations);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string robot = rigid_transform_problem(data.T_base_gripper[i].matrix());
    check_argument(robot.empty(), "hand-eye data: station ", i, ": T_base_gripper ", robot);
    const std::string camera = rigid_transform_problem(data.T_cam_target[i].matrix());
    check_argument(camera.empty(), "hand-eye data: station ", i, ": T_cam_target ", camera);
  }
  check_argument(has_two_rotation_axes(data.T_base_gripper),
                 "hand-eye data: degenerate, the robot does not rotate about two different axes "
                 "between the stations (identical stations, or one rotation axis only): X is "
                 "not determined");
}

HandEyeResult calibrate_hand_eye(const HandEyeData& data, const HandEyeOptions& options) {
  check_options(options, "HandEyeOptions");
  check_hand_eye_data(data, options);
  Stopwatch watch;
  HandEyeResult result;
  result.method = options.method;
  if (options.method != HandEyeMethod::kCeres) {
    result.T_gripper_cam = opencv_hand_eye(data, options.method);
    result.T_base_target = mean_target(data, result.T_gripper_cam);
  } else {
    // Seed: the closed form (Park or Daniilidis) with the lower camera-noise ML cost.
    Eigen::Isometry3d X0 = opencv_hand_eye(data, HandEyeMethod::kPark);
    Eigen::Isometry3d Y0 = mean_target(data, X0);
    {
      const Eigen::Isometry3d Xd = opencv_hand_eye(data, HandEyeMethod::kDaniilidis);
      const Eigen::Isometry3d Yd = mean_target(data, Xd);
      if (camera_cost(data, Xd, Yd, options) < camera_cost(data, X0, Y0, options)) {
        X0 = Xd;
        Y0 = Yd;
      }
    }
    double x[6];
    to_params(X0, x);
    double y[6];
    to_params(Y0, y);
    const double wct = 1.0 / options.camera_translation_sigma;
    const double wcr = 1.0 / options.camera_rotation_sigma;
    const bool robot_noise = options.robot_translation_sigma > 0.0;
    const std::size_t n = data.T_base_gripper.size();
    // Latent camera noise δ_i, seeded so that the robot poses are exact: δ_i = log(A_i Y⁻¹ B_i X).
    std::vector<std::array<double, 6>> delta(robot_noise ? n : 0);
    ceres::Problem problem;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Isometry3d& A = data.T_cam_target[i];
      const Eigen::Isometry3d& B = data.T_base_gripper[i];
      if (!robot_noise) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<StationResidual, 6, 6, 6>(
                                     new StationResidual(A, B, wct, wcr)),
                                 nullptr, x, y);
        continue;
      }
      const Vector6d d0 = log_se3(A * Y0.inverse() * B * X0);
      for (int k = 0; k < 6; ++k) delta[i][static_cast<std::size_t>(k)] = d0(k);
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RobotResidual, 6, 6, 6, 6>(new RobotResidual(
              A, B, 1.0 / options.robot_translation_sigma, 1.0 / options.robot_rotation_sigma)),
          nullptr, x, y, delta[i].data());
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<CameraPrior, 6, 6>(new CameraPrior(wct, wcr)), nullptr,
          delta[i].data());
    }
    ceres::Solver::Options so;
    so.linear_solver_type = robot_noise ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
    so.function_tolerance = 1e-14;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-14;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    result.T_gripper_cam = from_params(x);
    result.T_base_target = from_params(y);
    result.iterations = static_cast<int>(summary.iterations.size());
    result.message = summary.BriefReport();
    if (!summary.IsSolutionUsable()) result.status = HandEyeStatus::kFailed;
  }
  result.rms_residual =
      rms_residual(data, result.T_gripper_cam, result.T_base_target, options.target_size);
  result.seconds = watch.seconds();
  return result;
}

HandEyeData make_synthetic_hand_eye(const Eigen::Isometry3d& T_gripper_cam,
                                    const Eigen::Isometry3d& T_base_target,
                                    const SyntheticHandEyeOptions& o) {
  check_argument(o.stations >= 3, "make_synthetic_hand_eye: stations must be >= 3, got ",
                 o.stations);
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto noise = [&](double sr, double st) {
    Vector6d xi;
    xi << st * gauss(rng), st * gauss(rng), st * gauss(rng), sr * gauss(rng), sr * gauss(rng),
        sr * gauss(rng);
    return exp_se3(xi);
  };
  HandEyeData data;
  for (int i = 0; i < o.stations; ++i) {
    // Camera 150–250 mm above the target, looking at it, tilted by up to ~35°.
    const Eigen::Vector3d r(0.6 * uni(rng), 0.6 * uni(rng), 3.14159 * uni(rng));
    const Eigen::Matrix3d R_target_cam =
        rotation_from_rodrigues(Eigen::Vector3d(3.14159, 0, 0)) * rotation_from_rodrigues(r);
    const Eigen::Vector3d c_target =
        -R_target_cam.col(2) * (200.0 + 50.0 * uni(rng)) + Eigen::Vector3d(25, 25, 0);
    const Eigen::Isometry3d T_target_cam = make_transform(R_target_cam, c_target);
    const Eigen::Isometry3d T_base_gripper = T_base_target * T_target_cam * T_gripper_cam.inverse();
    data.T_base_gripper.push_back(T_base_gripper *
                                  noise(o.robot_rotation_noise, o.robot_translation_noise));
    data.T_cam_target.push_back(noise(o.camera_rotation_noise, o.camera_translation_noise) *
                                T_target_cam.inverse());
  }
  return data;
}

HandEyeData read_hand_eye_data(const std::filesystem::path& path) {
  const cv::FileStorage fs = io::open_storage(path);
  const cv::FileNode stations = fs["stations"];
  if (stations.empty() || !stations.isSeq())
    throw InputError(path.string(), "missing sequence 'stations'");
  check_limit(stations.size(), input_limits().max_items, path.string(), "hand-eye stations",
              "max_items");
  HandEyeData data;
  int index = 0;
  for (const cv::FileNode& node : stations) {
    if (!node.isMap()) {  // node[key] of a non-map asserts inside OpenCV (fuzzer finding)
      throw InputError(path.string(),
                       detail::concat("station ", index, " must be a mapping of two matrices"));
    }
    Eigen::Matrix4d M[2];
    const char* keys[2] = {"T_base_gripper", "T_cam_target"};
    for (int k = 0; k < 2; ++k) {
      const cv::Mat m = io::read_matrix(
          node[keys[k]], detail::concat("stations[", index, "].", keys[k]), 4, 4, path.string());
      cv::cv2eigen(m, M[k]);
      const std::string problem = rigid_transform_problem(M[k]);
      if (!problem.empty())
        throw InputError(path.string(),
                         detail::concat("station ", index, ": '", keys[k], "' ", problem));
    }
    data.T_base_gripper.emplace_back(M[0]);
    data.T_cam_target.emplace_back(M[1]);
    ++index;
  }
  if (data.T_base_gripper.size() < 3)
    throw InputError(path.string(), detail::concat("needs >= 3 stations, got ", index));
  return data;
}

void write_hand_eye_data(const std::filesystem::path& path, const HandEyeData& data) {
  io::write_storage(path, [&](cv::FileStorage& fs) {
    fs << "stations"
       << "[";
    for (std::size_t i = 0; i < data.T_base_gripper.size(); ++i) {
      cv::Mat a, b;
      cv::eigen2cv(Eigen::Matrix4d(data.T_base_gripper[i].matrix()), a);
      cv::eigen2cv(Eigen::Matrix4d(data.T_cam_target[i].matrix()), b);
      fs << "{"
         << "T_base_gripper" << a << "T_cam_target" << b << "}";
    }
    fs << "]";
  });
}

}  // namespace onlinesurg::control

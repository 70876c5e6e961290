#include "onlinesurg/control/handeye.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/io/yaml.hpp"

namespace onlinesurg::control {

const char* to_string(HandEyeMethod method) {
  switch (method) {
    case HandEyeMethod::kCeres:
      return "ceres";
    case HandEyeMethod::kTsai:
      return "tsai";
    case HandEyeMethod::kPark:
      return "park";
    case HandEyeMethod::kHoraud:
      return "horaud";
    case HandEyeMethod::kAndreff:
      return "andreff";
    case HandEyeMethod::kDaniilidis:
      return "daniilidis";
  }
  return "unknown";
}

bool HandEyeOptions::is_valid(std::string* why) const {
  if (!(target_size > 0.0 && std::isfinite(target_size)))
    return invalid(why, "target_size must be > 0");
  if (max_iterations < 1) return invalid(why, "max_iterations must be >= 1");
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

/// AX = XB residual of one station pair and one virtual point p of the camera frame: B X p − X A p
/// (mm), with B = B_j⁻¹B_i (gripper motion) and A = A_j A_i⁻¹ (camera motion).
struct PairResidual {
  PairResidual(const Eigen::Isometry3d& B, const Eigen::Isometry3d& A, const Eigen::Vector3d& p)
      : B_(B), Ap_(A * p), p_(p) {}
  template <typename T>
  static void transform(const T* x, const Eigen::Vector3d& q, T* out) {
    const T qq[3] = {T(q.x()), T(q.y()), T(q.z())};
    ceres::AngleAxisRotatePoint(x, qq, out);
    for (int k = 0; k < 3; ++k) out[k] += x[3 + k];
  }
  template <typename T>
  bool operator()(const T* x, T* residual) const {
    T xp[3], xap[3];
    transform(x, p_, xp);
    transform(x, Ap_, xap);
    for (int r = 0; r < 3; ++r) {
      T bxp = T(B_.translation()(r));
      for (int c = 0; c < 3; ++c) bxp += T(B_.linear()(r, c)) * xp[c];
      residual[r] = bxp - xap[r];
    }
    return true;
  }
  Eigen::Isometry3d B_;
  Eigen::Vector3d Ap_, p_;
};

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

}  // namespace

HandEyeResult calibrate_hand_eye(const HandEyeData& data, const HandEyeOptions& options) {
  check_options(options, "HandEyeOptions");
  check_argument(data.T_base_gripper.size() == data.T_cam_target.size(),
                 "calibrate_hand_eye: ", data.T_base_gripper.size(), " robot poses but ",
                 data.T_cam_target.size(), " camera poses");
  check_argument(data.T_base_gripper.size() >= 3, "calibrate_hand_eye: needs >= 3 stations, got ",
                 data.T_base_gripper.size());
  for (std::size_t i = 0; i < data.T_base_gripper.size(); ++i) {
    check_argument(
        data.T_base_gripper[i].matrix().allFinite() && data.T_cam_target[i].matrix().allFinite(),
        "calibrate_hand_eye: station ", i, " holds NaN/Inf");
  }
  Stopwatch watch;
  HandEyeResult result;
  result.method = options.method;
  if (options.method != HandEyeMethod::kCeres) {
    result.T_gripper_cam = opencv_hand_eye(data, options.method);
    result.T_base_target = mean_target(data, result.T_gripper_cam);
  } else {
    const Eigen::Isometry3d X0 = opencv_hand_eye(data, HandEyeMethod::kPark);
    double x[6];
    to_params(X0, x);
    ceres::Problem problem;
    const std::size_t n = data.T_base_gripper.size();
    const double L = options.target_size;
    const std::array<Eigen::Vector3d, 4> points = {
        Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(L, 0, 0), Eigen::Vector3d(0, L, 0),
        Eigen::Vector3d(0, 0, L)};
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) {
        const Eigen::Isometry3d B = data.T_base_gripper[j].inverse() * data.T_base_gripper[i];
        const Eigen::Isometry3d A = data.T_cam_target[j] * data.T_cam_target[i].inverse();
        for (const Eigen::Vector3d& p : points) {
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<PairResidual, 3, 6>(new PairResidual(B, A, p)),
              nullptr, x);
        }
      }
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
    so.function_tolerance = 1e-14;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-14;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    result.T_gripper_cam = from_params(x);
    result.T_base_target = mean_target(data, result.T_gripper_cam);
    result.iterations = static_cast<int>(summary.iterations.size());
    result.message = summary.BriefReport();
    if (!summary.IsSolutionUsable()) result.status = HandEyeStatus::kNoConvergence;
  }
  result.rms_residual =
      rms_residual(data, result.T_gripper_cam, result.T_base_target, options.target_size);
  result.elapsed_s = watch.seconds();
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
  HandEyeData data;
  int index = 0;
  for (const cv::FileNode& node : stations) {
    Eigen::Matrix4d M[2];
    const char* keys[2] = {"T_base_gripper", "T_cam_target"};
    for (int k = 0; k < 2; ++k) {
      cv::Mat m;
      try {
        node[keys[k]] >> m;
      } catch (const cv::Exception&) {
        m = cv::Mat();
      }
      if (m.empty() || m.rows != 4 || m.cols != 4) {
        throw InputError(path.string(), detail::concat("station ", index, ": '", keys[k],
                                                       "' must be a 4x4 matrix"));
      }
      m.convertTo(m, CV_64F);
      cv::cv2eigen(m, M[k]);
      if (!M[k].allFinite())
        throw InputError(path.string(),
                         detail::concat("station ", index, ": '", keys[k], "' holds NaN/Inf"));
      const Eigen::Matrix3d R = M[k].topLeftCorner<3, 3>();
      if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0) {
        throw InputError(path.string(), detail::concat("station ", index, ": '", keys[k],
                                                       "' is not a rigid transform"));
      }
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

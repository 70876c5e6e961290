#include "onlinesurg/camera/calibration_io.hpp"

#include <cmath>
#include <cstdint>
#include <opencv2/core/eigen.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/yaml.hpp"

namespace onlinesurg::camera {
namespace {

Distortion read_distortion(const cv::FileStorage& fs, const std::string& key,
                           const std::string& source) {
  const cv::Mat d = io::read_matrix(fs, key, 0, 0, source);
  const int n = static_cast<int>(d.total());
  if (d.rows != 1 && d.cols != 1) throw InputError(source, "key '" + key + "' must be a vector");
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    throw InputError(source, "key '" + key + "' has " + std::to_string(n) +
                                 " coefficients, expected 4, 5, 8, 12 or 14");
  }
  const auto c = [&](int i) { return i < n ? d.at<double>(i) : 0.0; };
  for (int i = 5; i < n; ++i) {
    if (c(i) != 0.0) {
      throw InputError(source, "key '" + key + "': rational/thin-prism/tilt terms (index " +
                                   std::to_string(i) +
                                   ") are not supported by the Bouguet model; they must be 0");
    }
  }
  // Real lenses, even fisheyes fitted with the Bouguet model, stay orders of magnitude below
  // this; beyond it the polynomial overflows in undistortion (hostile-input finding: k3 = 1e300
  // passed the invertibility check and every point came out NaN).
  constexpr double kMaxCoefficient = 1e6;
  static constexpr const char* kNames[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) {
    if (!(std::abs(c(i)) <= kMaxCoefficient)) {
      throw InputError(source,
                       detail::concat("key '", key, "': coefficient ", kNames[i], " = ", c(i),
                                      " is outside ±", kMaxCoefficient, " (not a lens)"));
    }
  }
  return Distortion{c(0), c(1), c(2), c(3), c(4)};
}

PinholeCamera read_camera_keys(const cv::FileStorage& fs, const std::string& matrix_key,
                               const std::string& dist_key, const std::string& source) {
  const cv::Mat K = io::read_matrix(fs, matrix_key, 3, 3, source);
  const Distortion distortion = read_distortion(fs, dist_key, source);
  const int width = io::read_int(fs, "image_width", source);
  const int height = io::read_int(fs, "image_height", source);
  if (width <= 0 || height <= 0)
    throw InputError(source, "image_width and image_height must be positive");
  io::check_image_size(static_cast<std::uint64_t>(width), static_cast<std::uint64_t>(height),
                       source);
  if (K.at<double>(1, 0) != 0.0 || K.at<double>(2, 0) != 0.0 || K.at<double>(2, 1) != 0.0 ||
      K.at<double>(2, 2) != 1.0) {
    throw InputError(
        source, "key '" + matrix_key + "' is not a calibration matrix (last row must be 0 0 1)");
  }
  if (!(K.at<double>(0, 0) > 0.0) || !(K.at<double>(1, 1) > 0.0)) {
    throw InputError(source, "key '" + matrix_key + "': focal lengths must be positive");
  }
  PinholeCamera camera(width, height,
                       Intrinsics{K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2),
                                  K.at<double>(1, 2), K.at<double>(0, 1)},
                       distortion);
  std::string why;
  if (!camera.distortion_invertible_over_image(&why)) throw InputError(source, why);
  return camera;
}

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

void write_camera_keys(cv::FileStorage& fs, const PinholeCamera& camera,
                       const std::string& matrix_key, const std::string& dist_key) {
  fs << matrix_key << to_cv(camera.K());
  const auto c = camera.distortion().coefficients();
  fs << dist_key << cv::Mat(1, 5, CV_64F, const_cast<double*>(c.data())).clone();
}

}  // namespace

PinholeCamera read_camera(const std::filesystem::path& path) {
  const cv::FileStorage fs = io::open_storage(path);
  return read_camera_keys(fs, "camera_matrix", "distortion_coefficients", path.string());
}

StereoRig read_stereo_rig(const std::filesystem::path& path) {
  const cv::FileStorage fs = io::open_storage(path);
  const std::string source = path.string();
  PinholeCamera left = read_camera_keys(fs, "M1", "D1", source);
  PinholeCamera right = read_camera_keys(fs, "M2", "D2", source);
  const cv::Mat R = io::read_matrix(fs, "R", 0, 0, source);
  const cv::Mat T = io::read_matrix(fs, "T", 0, 0, source);
  if (T.total() != 3) throw InputError(source, "key 'T' must hold 3 values (translation, mm)");
  Eigen::Matrix3d rotation;
  if (R.rows == 3 && R.cols == 3) {
    cv::cv2eigen(R, rotation);
  } else if (R.total() == 3) {
    rotation =
        rotation_from_rodrigues(Eigen::Vector3d(R.at<double>(0), R.at<double>(1), R.at<double>(2)));
  } else {
    throw InputError(source, "key 'R' must be a 3x3 rotation matrix or a Rodrigues 3-vector");
  }
  if (!((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm() < 1e-6) ||
      !(rotation.determinant() > 0.0)) {
    throw InputError(source, "key 'R' is not a rotation (RᵀR ≠ I or det ≤ 0)");
  }
  const Eigen::Vector3d t(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  StereoRig rig{std::move(left), std::move(right), make_transform(rotation, t)};
  if (std::string why; !rig.is_valid(&why)) throw InputError(source, why);
  return rig;
}

PinholeCamera read_camera_or_left(const std::filesystem::path& path) {
  const cv::FileStorage fs = io::open_storage(path);
  if (!fs["M1"].empty() && fs["camera_matrix"].empty()) return read_stereo_rig(path).left;
  return read_camera(path);
}

void write_camera(const std::filesystem::path& path, const PinholeCamera& camera) {
  io::write_storage(path, [&](cv::FileStorage& fs) {
    fs << "image_width" << camera.width() << "image_height" << camera.height();
    write_camera_keys(fs, camera, "camera_matrix", "distortion_coefficients");
  });
}

void write_stereo_rig(const std::filesystem::path& path, const StereoRig& rig) {
  check_argument(rig.left.width() == rig.right.width() && rig.left.height() == rig.right.height(),
                 "write_stereo_rig: both cameras must have the same image size");
  io::write_storage(path, [&](cv::FileStorage& fs) {
    fs << "image_width" << rig.left.width() << "image_height" << rig.left.height();
    write_camera_keys(fs, rig.left, "M1", "D1");
    write_camera_keys(fs, rig.right, "M2", "D2");
    fs << "R" << to_cv(rig.T_right_left.linear());
    fs << "T" << to_cv(rig.T_right_left.translation());
  });
}

}  // namespace onlinesurg::camera

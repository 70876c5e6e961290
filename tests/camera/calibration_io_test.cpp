#include "onlinesurg/camera/calibration_io.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "../io/temp_dir.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::camera {
namespace {
namespace fs = std::filesystem;

std::string error_reading(const fs::path& path) {
  try {
    (void)read_camera(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Writes a file the way OpenCV's calibration sample does (cv::FileStorage directly).
void write_opencv_style(const fs::path& path, const cv::Mat& K, const cv::Mat& D, int w = 640,
                        int h = 480) {
  cv::FileStorage fs(path.string(), cv::FileStorage::WRITE);
  fs << "image_width" << w << "image_height" << h << "camera_matrix" << K
     << "distortion_coefficients" << D;
}

TEST(CalibrationIo, ReadsTheEmbeddedNanEyeRig) {
  const StereoRig rig = read_stereo_rig(ONLINESURG_DATA_DIR "/calibration/naneye_stereo.yaml");
  EXPECT_EQ(rig.left.width(), 250);
  EXPECT_DOUBLE_EQ(rig.left.intrinsics().fx, 216.0);
  EXPECT_NEAR(rig.baseline(), 1.2, 0.01);  // Table 3.2
  EXPECT_NEAR(rig.T_right_left.translation().x(), -1.20088, 1e-12);
  const PinholeCamera left = read_camera(ONLINESURG_DATA_DIR "/calibration/naneye_left.yaml");
  EXPECT_EQ(left.K(), rig.left.K());
  EXPECT_EQ(left.distortion().coefficients(), rig.left.distortion().coefficients());
}

TEST(CalibrationIo, ReadsFilesWrittenByOpenCV) {
  const fs::path dir = onlinesurg::testing::make_temp_dir();
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 505, 240, 0, 0, 1);
  write_opencv_style(dir / "cam.yml", K,
                     (cv::Mat_<double>(5, 1) << -0.1, 0.01, 0.001, -0.002, 0.0));
  const PinholeCamera cam = read_camera(dir / "cam.yml");
  EXPECT_DOUBLE_EQ(cam.intrinsics().fy, 505);
  EXPECT_DOUBLE_EQ(cam.distortion().p2, -0.002);
  // Eight coefficients (rational model) are accepted when the extra terms are zero.
  write_opencv_style(dir / "cam8.yml", K, (cv::Mat_<double>(1, 8) << -0.1, 0.01, 0, 0, 0, 0, 0, 0));
  EXPECT_DOUBLE_EQ(read_camera(dir / "cam8.yml").distortion().k1, -0.1);
}

TEST(CalibrationIo, WriteReadRoundTrip) {
  const fs::path dir = onlinesurg::testing::make_temp_dir();
  const StereoRig rig = read_stereo_rig(ONLINESURG_DATA_DIR "/calibration/naneye_stereo.yaml");
  write_stereo_rig(dir / "rig.yaml", rig);
  const StereoRig back = read_stereo_rig(dir / "rig.yaml");
  EXPECT_LT((back.T_right_left.matrix() - rig.T_right_left.matrix()).norm(), 1e-15);
  EXPECT_EQ(back.right.K(), rig.right.K());
  write_camera(dir / "left.yaml", rig.left);
  EXPECT_EQ(read_camera(dir / "left.yaml").distortion().coefficients(),
            rig.left.distortion().coefficients());
}

TEST(CalibrationIo, BadFilesGiveErrorsNamingTheKey) {
  const fs::path dir = onlinesurg::testing::make_temp_dir();
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 505, 240, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.1, 0.01, 0, 0, 0);
  {
    cv::FileStorage fs((dir / "nokey.yml").string(), cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << K;
  }
  EXPECT_NE(error_reading(dir / "nokey.yml").find("missing key 'distortion_coefficients'"),
            std::string::npos);
  write_opencv_style(dir / "size.yml", cv::Mat::eye(3, 4, CV_64F), D);
  EXPECT_NE(error_reading(dir / "size.yml").find("'camera_matrix' is 3x4, expected 3x3"),
            std::string::npos);
  cv::Mat K_nan = K.clone();
  K_nan.at<double>(0, 0) = std::nan("");
  write_opencv_style(dir / "nan.yml", K_nan, D);
  EXPECT_NE(error_reading(dir / "nan.yml").find("non-finite"), std::string::npos);
  write_opencv_style(dir / "rational.yml", K,
                     (cv::Mat_<double>(1, 8) << -0.1, 0.01, 0, 0, 0, 0.2, 0, 0));
  EXPECT_NE(error_reading(dir / "rational.yml").find("not supported"), std::string::npos);
  write_opencv_style(dir / "coeffs.yml", K, (cv::Mat_<double>(1, 3) << -0.1, 0.01, 0));
  EXPECT_NE(error_reading(dir / "coeffs.yml").find("3 coefficients"), std::string::npos);
  io::write_file_atomic(dir / "garbage.yml", std::string_view("%YAML:1.0\n[[[ not: yaml"));
  EXPECT_NE(error_reading(dir / "garbage.yml").find("garbage.yml"), std::string::npos);
  EXPECT_NE(error_reading(dir / "absent.yml").find("no such file"), std::string::npos);
}

TEST(CalibrationIo, HostileFilesAreRefusedNamingTheFile) {
  const fs::path dir = onlinesurg::testing::make_temp_dir();
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 505, 240, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.1, 0.01, 0, 0, 0);
  // A resolution above max_image_side got past the caps of the commands reading it.
  write_opencv_style(dir / "wide.yml", K, D, 40000, 480);
  EXPECT_NE(error_reading(dir / "wide.yml").find("max_image_side"), std::string::npos);
  // 40,000 nested brackets crashed inside cv::FileStorage (stack overflow).
  io::write_file_atomic(dir / "deep.yml",
                        "a: " + std::string(40000, '[') + std::string(40000, ']') + "\n");
  EXPECT_NE(error_reading(dir / "deep.yml").find("deep.yml"), std::string::npos);
  // Read as 276447231 before.
  io::write_file_atomic(dir / "int.yml", std::string_view("image_width: 99999999999999\n"));
  EXPECT_NE(error_reading(dir / "int.yml").find("outside the range of int"), std::string::npos);
  // A matrix header claiming far more elements than its data holds.
  io::write_file_atomic(dir / "claim.yml",
                        std::string_view("%YAML:1.0\nimage_width: 640\nimage_height: 480\n"
                                         "camera_matrix: !!opencv-matrix\n  rows: 100000\n"
                                         "  cols: 100000\n  dt: d\n  data: [1, 2, 3]\n"));
  EXPECT_NE(error_reading(dir / "claim.yml").find("claims 100000x100000"), std::string::npos);
}

TEST(CalibrationIo, RejectsNonInvertibleLenses) {
  // A non-monotonic radial polynomial inside the image: the inversion would be ambiguous.
  const fs::path dir = onlinesurg::testing::make_temp_dir();
  write_opencv_style(dir / "fold.yml",
                     (cv::Mat_<double>(3, 3) << 150, 0, 124.5, 0, 150, 124.5, 0, 0, 1),
                     (cv::Mat_<double>(1, 5) << -0.5, 0, 0, 0, 0), 250, 250);
  EXPECT_NE(error_reading(dir / "fold.yml").find("not invertible"), std::string::npos);
}

TEST(CalibrationIo, CoefficientsNoLensHasAreRefused) {
  // Hostile-input finding: k3 = 1e300 is monotonic, so it passed the invertibility check, and
  // every point then came out of undistortion as NaN (exit 1 instead of a refused file).
  const fs::path dir = onlinesurg::testing::make_temp_dir();
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 505, 240, 0, 0, 1);
  write_opencv_style(dir / "k3.yml", K, (cv::Mat_<double>(1, 5) << -0.1, 0.01, 0, 0, 1e300));
  EXPECT_NE(error_reading(dir / "k3.yml")
                .find("coefficient k3 = 1.0000000000000001e+300 is outside ±1000000"),
            std::string::npos)
      << error_reading(dir / "k3.yml");
  write_opencv_style(dir / "p1.yml", K, (cv::Mat_<double>(1, 5) << 0, 0, -2e6, 0, 0));
  EXPECT_NE(error_reading(dir / "p1.yml").find("coefficient p1"), std::string::npos);
  // A strong but real wide-angle lens stays accepted.
  write_opencv_style(dir / "wide.yml", K, (cv::Mat_<double>(1, 5) << -0.3, 0.1, 0, 0, -0.02));
  EXPECT_EQ(error_reading(dir / "wide.yml"), "");
}

TEST(CalibrationIo, StereoRotationMustBeARotation) {
  const fs::path dir = onlinesurg::testing::make_temp_dir();
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 505, 240, 0, 0, 1);
  const cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  cv::FileStorage fs((dir / "rig.yml").string(), cv::FileStorage::WRITE);
  fs << "image_width" << 640 << "image_height" << 480 << "M1" << K << "D1" << D << "M2" << K << "D2"
     << D;
  fs << "R" << cv::Mat::eye(3, 3, CV_64F) * 2.0 << "T" << (cv::Mat_<double>(3, 1) << -1.2, 0, 0);
  fs.release();
  EXPECT_THROW((void)read_stereo_rig(dir / "rig.yml"), InputError);
}

TEST(CalibrationIo, StereoBaselineAlongTheOpticalAxisIsRefused) {
  const fs::path dir = onlinesurg::testing::make_temp_dir();
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 505, 240, 0, 0, 1);
  const cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  const auto write = [&](const std::string& name, const cv::Mat& T) {
    cv::FileStorage fs((dir / name).string(), cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480 << "M1" << K << "D1" << D << "M2" << K
       << "D2" << D << "R" << cv::Mat::eye(3, 3, CV_64F) << "T" << T;
  };
  write("forward.yml", (cv::Mat_<double>(3, 1) << 0.05, 0, 1.2));  // epipole near the centre
  write("zero.yml", (cv::Mat_<double>(3, 1) << 0, 0, 0));
  write("lateral.yml", (cv::Mat_<double>(3, 1) << -1.2, 0, 0.05));
  try {
    (void)read_stereo_rig(dir / "forward.yml");
    ADD_FAILURE() << "a baseline along the optical axis was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("optical axis"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("forward.yml"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)read_stereo_rig(dir / "zero.yml"), InputError);
  EXPECT_NO_THROW((void)read_stereo_rig(dir / "lateral.yml"));
}

}  // namespace
}  // namespace onlinesurg::camera

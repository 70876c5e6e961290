#include "onlinesurg/control/structure_extraction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {
namespace {

// The NanEye-like rectified camera: 250×250, f = 216 px, b = 1.2 mm (at 8 mm: 32.4 px).
const RectifiedCamera kCamera{{216.0, 216.0, 124.5, 124.5, 0.0}, 1.2};
constexpr double kD0 = 32.4;    // disparity at the principal point, px
constexpr double kGrad = 0.02;  // disparity gradient along u: a plane tilted about the y axis

/// The marked curve in the image, px: v = 124.5 + 30 sin(2π (u − 20) / 210), u ∈ [20, 230].
double curve_v(double u) {
  return 124.5 + 30.0 * std::sin(2.0 * std::numbers::pi * (u - 20) / 210);
}
double curve_slope(double u) {
  return 30.0 * 2.0 * std::numbers::pi / 210 * std::cos(2.0 * std::numbers::pi * (u - 20) / 210);
}

/// A projected-pattern-like image: 3×3 px cells alternating 40 / 220 (a checkerboard), times a
/// slow fall-off, times 0.3 on a 9 px wide line along curve_v (anti-aliased over a pixel).
cv::Mat marked_image(bool with_line, bool straight = false) {
  cv::Mat image(250, 250, CV_8UC1);
  for (int v = 0; v < 250; ++v) {
    for (int u = 0; u < 250; ++u) {
      const bool white = ((u / 3) + (v / 3)) % 2 == 0;
      const double falloff = 1.0 - 0.3 * ((u - 125.0) * (u - 125.0) + (v - 125.0) * (v - 125.0)) /
                                       (2.0 * 125.0 * 125.0);
      double albedo = 1.0;
      if (with_line && u >= 20 && u <= 230) {
        const double d =
            straight ? std::abs(v - 124.5)
                     : std::abs(v - curve_v(u)) / std::sqrt(1.0 + curve_slope(u) * curve_slope(u));
        albedo = 1.0 - 0.7 * std::clamp(5.0 - d, 0.0, 1.0);  // 4.5 px half width
      }
      image.at<std::uint8_t>(v, u) =
          cv::saturate_cast<std::uint8_t>((white ? 220.0 : 40.0) * falloff * albedo);
    }
  }
  return image;
}

/// The disparity of the tilted plane, d = d0 + g (u − cx), exact on every pixel.
cv::Mat plane_disparity() {
  cv::Mat d(250, 250, CV_32FC1);
  for (int v = 0; v < 250; ++v)
    for (int u = 0; u < 250; ++u) d.at<float>(v, u) = static_cast<float>(kD0 + kGrad * (u - 124.5));
  return d;
}

/// The camera-frame point of pixel (u, v) on that plane (z = f b / d).
Eigen::Vector3d plane_point(double u, double v) {
  const double z = 216.0 * 1.2 / (kD0 + kGrad * (u - 124.5));
  return {(u - 124.5) / 216.0 * z, (v - 124.5) / 216.0 * z, z};
}

TEST(StructureExtraction, FindsTheMarkedCurveAndItsPlaneOnASyntheticImage) {
  const StructureExtractionResult r =
      extract_structure(marked_image(true), plane_disparity(), kCamera);
  ASSERT_EQ(r.status, StructureStatus::kOk) << r.message;
  ASSERT_TRUE(r.path.has_value());
  // The centre line in the image against the closed-form curve (vertical distance times the
  // slope factor: the normal distance to first order).
  double s2 = 0.0, worst = 0.0;
  for (const Eigen::Vector2d& p : r.centreline_px) {
    const double e =
        std::abs(p.y() - curve_v(p.x())) / std::sqrt(1.0 + curve_slope(p.x()) * curve_slope(p.x()));
    s2 += e * e;
    worst = std::max(worst, e);
  }
  const double rms_px = std::sqrt(s2 / r.centreline_px.size());
  RecordProperty("centreline_rms_px", std::to_string(rms_px));
  EXPECT_LT(rms_px, 0.3);
  EXPECT_LT(worst, 1.0);
  // It spans the line (the skeleton stops about a half width short of each flat cap).
  EXPECT_LT(r.centreline_px.front().x(), 30.0);
  EXPECT_GT(r.centreline_px.back().x(), 220.0);
  // The plane: normal ∝ (g f, 0, d0) (1/z is linear in the normalised image coordinates).
  const Eigen::Vector3d n_true = Eigen::Vector3d(kGrad * 216.0, 0.0, kD0).normalized();
  const Eigen::Vector3d n = r.T_cam_cut.linear().col(2);
  EXPECT_GT(n.dot(n_true), std::cos(0.2 * std::numbers::pi / 180.0));  // within 0.2°
  // exact disparity, read at the rounded pixel: ≤ 0.5 px · 0.02 px/px = 0.01 px ≈ 2.5 µm of depth
  EXPECT_LT(r.plane_rms_mm, 5e-3);
  EXPECT_LE(r.outliers, 2);  // a 3σ rule on exact data still trims a tail point or two
  // The frame: x is the camera's x in the plane, right-handed, the path runs towards +x.
  EXPECT_NEAR(r.T_cam_cut.linear().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(r.T_cam_cut.linear().col(0).y(), 0.0, 2e-3);  // −n_x n_y: the normal's error
  EXPECT_LT(r.path_mm.front().x(), r.path_mm.back().x());
  // Against the true 3D curve expressed in the extracted frame, mm.
  std::vector<Eigen::Vector2d> truth;
  for (double u = 20.0; u <= 230.0; u += 0.5)
    truth.push_back(to_cut_plane(r.T_cam_cut, plane_point(u, curve_v(u))));
  const PathDeviation d = path_deviation(PlanarPath(truth), r.path_mm);
  RecordProperty("path_rms_mm", std::to_string(d.rms));
  EXPECT_LT(d.rms, 0.3 * 8.0 / 216.0);  // the 0.3 px of the image at ~8 mm
  EXPECT_GT(r.path->length(), 0.9 * PlanarPath(truth).length());
}

TEST(StructureExtraction, NoMarkingIsNoStructure) {
  const StructureExtractionResult r =
      extract_structure(marked_image(false), plane_disparity(), kCamera);
  EXPECT_EQ(r.status, StructureStatus::kNoStructure);
  EXPECT_NE(r.message.find("no marking"), std::string::npos) << r.message;
  EXPECT_FALSE(r.path.has_value());
  EXPECT_STREQ(to_string(r.status), "no_structure");
}

TEST(StructureExtraction, AStraightLineLeavesThePlaneUndetermined) {
  const StructureExtractionResult r =
      extract_structure(marked_image(true, true), plane_disparity(), kCamera);
  EXPECT_EQ(r.status, StructureStatus::kFailed);
  EXPECT_NE(r.message.find("straight"), std::string::npos) << r.message;
}

TEST(StructureExtraction, WithoutDisparityItFails) {
  const cv::Mat none(250, 250, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  const StructureExtractionResult r = extract_structure(marked_image(true), none, kCamera);
  EXPECT_EQ(r.status, StructureStatus::kFailed);
  EXPECT_NE(r.message.find("disparity"), std::string::npos) << r.message;
}

TEST(StructureExtraction, RejectsBadInput) {
  const cv::Mat image = marked_image(true);
  EXPECT_THROW((void)extract_structure(cv::Mat(), plane_disparity(), kCamera), InvalidArgument);
  EXPECT_THROW((void)extract_structure(image, cv::Mat(10, 10, CV_32FC1), kCamera), InvalidArgument);
  RectifiedCamera bad = kCamera;
  bad.baseline_mm = 0.0;
  EXPECT_THROW((void)extract_structure(image, plane_disparity(), bad), InvalidArgument);
  StructureExtractionOptions o;
  o.background_px = o.smoothing_px;
  EXPECT_THROW((void)extract_structure(image, plane_disparity(), kCamera, o), InvalidArgument);
}

TEST(DisparityPoints, TheTiltedPlaneOnEveryFifthPixel) {
  cv::Mat d = plane_disparity();
  d.at<float>(10, 20) = std::numeric_limits<float>::quiet_NaN();  // invalid pixels give no point
  d.at<float>(10, 25) = 0.0F;
  d.at<float>(11, 25) = -3.0F;  // not on the stride's grid: never read
  const std::vector<Eigen::Vector3d> points = disparity_points(d, kCamera, 5);
  ASSERT_EQ(points.size(), 50u * 50u - 2u);
  std::size_t i = 0;
  for (int v = 0; v < 250; v += 5) {
    for (int u = 0; u < 250; u += 5) {
      if (v == 10 && (u == 20 || u == 25)) continue;
      // the closed form z = f b / (d0 + g (u − cx)) through the pixel's ray
      EXPECT_LT((points[i] - plane_point(u, v)).norm(), 1e-5) << u << ", " << v;
      ++i;
    }
  }
  EXPECT_EQ(disparity_points(d, kCamera, 1).size(), 250u * 250u - 3u);
}

TEST(DisparityPoints, RejectsBadInput) {
  EXPECT_THROW((void)disparity_points(cv::Mat(4, 4, CV_8UC1), kCamera), InvalidArgument);
  EXPECT_THROW((void)disparity_points(plane_disparity(), kCamera, 0), InvalidArgument);
  RectifiedCamera bad = kCamera;
  bad.intrinsics.fx = 0.0;
  EXPECT_THROW((void)disparity_points(plane_disparity(), bad), InvalidArgument);
}

TEST(PathDeviation, OffsetPointsOfAStraightPath) {
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i <= 10; ++i) line.emplace_back(i, 0.0);
  const std::vector<Eigen::Vector2d> points{{1.0, 0.1}, {2.0, -0.1}, {5.0, 0.3}, {7.5, 0.0}};
  const PathDeviation d = path_deviation(PlanarPath(line), points);
  EXPECT_EQ(d.count, 4u);
  EXPECT_NEAR(d.max, 0.3, 1e-9);
  EXPECT_NEAR(d.rms, std::sqrt((0.01 + 0.01 + 0.09) / 4.0), 1e-9);
}

}  // namespace
}  // namespace onlinesurg::control

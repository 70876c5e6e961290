#include "onlinesurg/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <string_view>
#include <thread>
#include <vector>

#include "onlinesurg/camera/stereo_rig.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/rig.hpp"

namespace onlinesurg::sim {
namespace {

/// A small NanEye-like rig (same lens, 64×64 px) so the tests stay fast.
camera::StereoRig small_rig() {
  camera::StereoRig rig = naneye_stereo_rig();
  return {rig.left.resized(64, 64), rig.right.resized(64, 64), rig.T_right_left};
}

/// The Table 3.2 rig (rotated, off-axis), resized.
camera::StereoRig table_rig() {
  camera::StereoRig rig = small_rig();
  const Eigen::Vector3d r(0.00151, -0.00854, -0.00602);
  rig.T_right_left.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  rig.T_right_left.translation() = Eigen::Vector3d(-1.20088, -0.00424, 0.01008);
  return rig;
}

Scene plane_scene(double z, double albedo = 0.8, double ambient = 0.05) {
  Scene scene;
  scene.set_ambient(ambient);
  scene.add_plane({0, 0, z}, {0, 0, -1}, {.albedo = albedo});
  scene.commit();
  return scene;
}

TEST(StereoRenderer, FrontoParallelPlaneDisparityIsFocalTimesBaselineOverDepth) {
  const camera::StereoRig rig = naneye_stereo_rig();  // full 250×250
  const StereoRenderer renderer(rig, {.samples_per_pixel = 1, .threads = 2});
  for (const double z : {4.0, 10.0, 15.0}) {
    const Scene scene = plane_scene(z);
    const StereoFrame frame = renderer.render(scene, nullptr);
    const double expected = 216.0 * 1.2 / z;
    // The map is float (PFM): exact up to float rounding, |error| ≤ half an ulp (< 1e-6 px for
    // d < 16 px; 3.8e-6 px at d = 64.8 px, z = 4 mm). The double value it is rounded from is
    // checked to 1e-9 px below.
    const double tolerance = std::max(1e-6, 0.5 * std::numeric_limits<float>::epsilon() * expected);
    double worst = 0.0;
    for (int r = 0; r < frame.disparity.rows; ++r) {
      for (int c = 0; c < frame.disparity.cols; ++c) {
        const float d = frame.disparity.at<float>(r, c);
        ASSERT_TRUE(std::isfinite(d)) << r << "," << c;
        worst = std::max(worst, std::abs(d - expected));
        const float depth = frame.left.depth.at<float>(r, c);
        if (std::isfinite(depth)) {
          EXPECT_NEAR(depth, z, 1e-5 * z);
        }
      }
    }
    EXPECT_LE(worst, tolerance) << "z = " << z;
    for (int r = 0; r < 250; r += 31) {
      for (int c = 0; c < 250; c += 29) {
        const Rectification& rect = frame.rectification;
        const Eigen::Vector3d ray((c - rect.cx) / rect.focal_px, (r - rect.cy) / rect.focal_px,
                                  1.0);
        const auto hit = scene.intersect(Eigen::Vector3d::Zero(), ray.normalized());
        ASSERT_TRUE(hit.has_value());
        EXPECT_NEAR(rect.disparity(hit->point), expected, 1e-9);
      }
    }
  }
}

TEST(StereoRenderer, RectifiedDisparityTriangulatesToTheSurface) {
  // With a rotated rig, (u, v) and (u − d, v) in the rectified pair must be rays that meet on the
  // surface point seen by the rectified left ray.
  const camera::StereoRig rig = table_rig();
  const StereoRenderer renderer(rig, {.samples_per_pixel = 1, .threads = 1});
  Scene scene;
  scene.add_sphere({0.3, -0.2, 7.0}, 2.0);
  scene.add_plane({0, 0, 12}, {0.2, 0.1, -1});
  scene.commit();
  const StereoFrame frame = renderer.render(scene, nullptr);
  const Rectification& rect = frame.rectification;
  EXPECT_NEAR(rect.baseline_mm, rig.baseline(), 1e-12);
  int checked = 0;
  for (int r = 2; r < 64; r += 5) {
    for (int c = 2; c < 64; c += 5) {
      const float d = frame.disparity.at<float>(r, c);
      ASSERT_TRUE(std::isfinite(d));
      const Eigen::Vector3d left_rect((c - rect.cx) / rect.focal_px, (r - rect.cy) / rect.focal_px,
                                      1.0);
      const Eigen::Vector3d right_rect((c - d - rect.cx) / rect.focal_px,
                                       (r - rect.cy) / rect.focal_px, 1.0);
      const Eigen::Isometry3d T_left_right = rig.T_right_left.inverse();
      const camera::Ray rays[2] = {
          {Eigen::Vector3d::Zero(), rect.R_rect_left.transpose() * left_rect.normalized()},
          {T_left_right.translation(),
           T_left_right.linear() * rect.R_rect_right.transpose() * right_rect.normalized()}};
      const auto tri = camera::intersect_rays(rays);
      ASSERT_TRUE(tri.has_value());
      EXPECT_LT(tri->max_ray_distance, 1e-5);  // float disparity
      const auto hit = scene.intersect(Eigen::Vector3d::Zero(), rays[0].direction);
      ASSERT_TRUE(hit.has_value());
      EXPECT_LT((tri->point - hit->point).norm(), 1e-4 * hit->point.z());
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(StereoRenderer, PlaneRadianceMatchesAnalyticLambert) {
  const camera::StereoRig rig = small_rig();
  const StereoRenderer renderer(rig, {.samples_per_pixel = 1, .jitter = false, .threads = 1});
  const double z = 8.0;
  const double albedo = 0.7;
  const double ambient = 0.05;
  const Scene scene = plane_scene(z, albedo, ambient);
  const cv::Mat white(40, 40, CV_8UC1, cv::Scalar(255));
  const Projector projector = Projector::with_camera_lens(rig.left, white);
  const StereoFrame frame = renderer.render(scene, &projector);
  const Eigen::Vector3d P = projector.position();
  const double I = projector.placement().intensity;
  int lit = 0;
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 64; ++c) {
      const auto ray = rig.left.ray(Eigen::Vector2d(c, r));
      ASSERT_TRUE(ray.has_value());
      const Eigen::Vector3d X = *ray * (z / ray->z());
      const Eigen::Vector3d l = P - X;
      const double lambert =
          I * (-l.z() / l.norm()) / l.squaredNorm();  // n = (0, 0, −1) faces the light
      const bool is_lit = frame.left.cells.at<int>(r, c) >= 0;
      lit += is_lit ? 1 : 0;
      const double expected = albedo * (ambient + (is_lit ? lambert : 0.0));
      EXPECT_NEAR(frame.left.radiance.at<float>(r, c), expected, 1e-6 * expected) << r << "," << c;
      EXPECT_EQ(frame.left.image.at<std::uint8_t>(r, c),
                static_cast<int>(std::lround(std::min(expected, 1.0) * 255.0)));
    }
  }
  EXPECT_GT(lit, 64 * 64 / 2);  // the projector lights most of the view at 8 mm
}

TEST(StereoRenderer, TextureScalesTheAlbedoAtTheHitPoint) {
  const camera::StereoRig rig = small_rig();
  const StereoRenderer renderer(rig, {.samples_per_pixel = 1, .jitter = false, .threads = 1});
  const double z = 8.0;
  // A 3×2 texture with distinct values, 0.3 mm texels: the bilinear value at the hit point,
  // computed here independently, must scale the untextured radiance exactly.
  cv::Mat texels = (cv::Mat_<float>(2, 3) << 0.2F, 1.0F, 0.6F, 0.9F, 0.4F, 0.1F);
  auto texture = std::make_shared<Texture>();
  texture->image = texels;
  texture->texel_mm = 0.3;
  texture->origin = {0.1, -0.2, 0.0};
  Scene plain;
  plain.add_plane({0, 0, z}, {0, 0, -1}, {.albedo = 0.7});
  plain.commit();
  Scene textured;
  textured.add_plane({0, 0, z}, {0, 0, -1}, {.albedo = 0.7, .texture = texture});
  textured.commit();
  const cv::Mat white(40, 40, CV_8UC1, cv::Scalar(255));
  const Projector projector = Projector::with_camera_lens(rig.left, white);
  const StereoFrame a = renderer.render(plain, &projector);
  const StereoFrame b = renderer.render(textured, &projector);
  const auto texel = [&](long long r, long long c) {
    const int rr = static_cast<int>(((r % 2) + 2) % 2);
    const int cc = static_cast<int>(((c % 3) + 3) % 3);
    return static_cast<double>(texels.at<float>(rr, cc));
  };
  double lo = 1.0;
  double hi = 0.0;
  for (int r = 0; r < 64; r += 3) {
    for (int c = 0; c < 64; c += 3) {
      const auto ray = rig.left.ray(Eigen::Vector2d(c, r));
      ASSERT_TRUE(ray.has_value());
      const Eigen::Vector3d X = *ray * (z / ray->z());
      const double u = (X.x() - 0.1) / 0.3;
      const double v = (X.y() + 0.2) / 0.3;
      const auto iu = static_cast<long long>(std::floor(u));
      const auto iv = static_cast<long long>(std::floor(v));
      const double au = u - std::floor(u);
      const double av = v - std::floor(v);
      const double t = (1 - av) * ((1 - au) * texel(iv, iu) + au * texel(iv, iu + 1)) +
                       av * ((1 - au) * texel(iv + 1, iu) + au * texel(iv + 1, iu + 1));
      EXPECT_NEAR(b.left.radiance.at<float>(r, c), t * a.left.radiance.at<float>(r, c),
                  2e-6 * a.left.radiance.at<float>(r, c))
          << r << "," << c;
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  }
  EXPECT_LT(lo, 0.3);  // the samples cover the texture's range
  EXPECT_GT(hi, 0.8);
  // Invalid textures are rejected when the object is added.
  auto bad = std::make_shared<Texture>();
  bad->image = cv::Mat(2, 2, CV_32FC1, cv::Scalar(1.5));
  Scene s;
  EXPECT_THROW(s.add_plane({0, 0, z}, {0, 0, -1}, {.texture = bad}), InvalidArgument);
  bad->image = texels;
  bad->u_axis = {2, 0, 0};
  EXPECT_THROW(s.add_plane({0, 0, z}, {0, 0, -1}, {.texture = bad}), InvalidArgument);
  EXPECT_THROW((void)Texture::from_image(cv::Mat()), InvalidArgument);
  const cv::Mat eight = (cv::Mat_<std::uint8_t>(1, 2) << 0, 255);
  const cv::Mat scaled = Texture::from_image(eight);
  EXPECT_FLOAT_EQ(scaled.at<float>(0, 1), 1.0F);
}

TEST(StereoRenderer, ZeroDistortionProjectorMapsCellsLikeAPinhole) {
  const camera::StereoRig rig = small_rig();
  const StereoRenderer renderer(rig, {.samples_per_pixel = 1, .threads = 2});
  const double z = 10.0;
  const Scene scene = plane_scene(z);
  const double f = 30.0;
  const double cx = 19.5;
  const double cy = 19.5;
  const camera::PinholeCamera lens(40, 40, {f, f, cx, cy, 0.0});
  for (const double rotation_deg : {0.0, 3.0}) {
    ProjectorPlacement placement;
    placement.rotation_deg = rotation_deg;
    const Projector projector(lens, random_binary_pattern(40, 40, 7), placement);
    const StereoFrame frame = renderer.render(scene, &projector);
    const double a = rotation_deg * std::numbers::pi / 180.0;
    Eigen::Matrix3d Rz;
    Rz << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
    int compared = 0;
    for (int r = 0; r < 64; ++r) {
      for (int c = 0; c < 64; ++c) {
        const auto ray = rig.left.ray(Eigen::Vector2d(c, r));
        ASSERT_TRUE(ray.has_value());
        const Eigen::Vector3d X = *ray * (z / ray->z());
        const Eigen::Vector3d Xp = Rz.transpose() * (X - placement.position_mm);
        const double u = f * Xp.x() / Xp.z() + cx;
        const double v = f * Xp.y() / Xp.z() + cy;
        const bool inside = u >= -0.5 && v >= -0.5 && u <= 39.5 && v <= 39.5;
        const int cell = frame.left.cells.at<int>(r, c);
        if (!inside) {
          EXPECT_EQ(cell, -1);
          continue;
        }
        // Skip points within 1e-6 px of a cell border, where rounding may go either way.
        const double du = std::abs(u + 0.5 - std::round(u + 0.5));
        const double dv = std::abs(v + 0.5 - std::round(v + 0.5));
        if (du < 1e-6 || dv < 1e-6) continue;
        const int expected =
            static_cast<int>(std::floor(v + 0.5)) * 40 + static_cast<int>(std::floor(u + 0.5));
        EXPECT_EQ(cell, expected) << r << "," << c;
        const cv::Vec2f uv = frame.left.pattern_coords.at<cv::Vec2f>(r, c);
        EXPECT_NEAR(uv[0], u, 1e-4);
        EXPECT_NEAR(uv[1], v, 1e-4);
        ++compared;
      }
    }
    EXPECT_GT(compared, 1000);
  }
}

TEST(StereoRenderer, InvertedLensRoundTripsWithTheCameraCore) {
  const camera::StereoRig rig = table_rig();
  const StereoRenderer renderer(rig, {.samples_per_pixel = 4, .threads = 1});
  for (int cam = 0; cam < 2; ++cam) {
    const camera::PinholeCamera& camera = cam == 0 ? rig.left : rig.right;
    for (int r = 0; r < 64; r += 3) {
      for (int c = 0; c < 64; c += 3) {
        const auto directions = renderer.sample_directions(cam, c, r);
        const auto pixels = renderer.sample_pixels(c, r);
        ASSERT_EQ(directions.size(), 4u);
        for (std::size_t k = 0; k < 4; ++k) {
          EXPECT_LT(std::abs(pixels[k].x() - c), 0.5);
          EXPECT_LT(std::abs(pixels[k].y() - r), 0.5);
          const auto back = camera.project(directions[k]);
          ASSERT_TRUE(back.has_value());
          EXPECT_LT((*back - pixels[k]).norm(), 1e-4)
              << "camera " << cam << " pixel " << c << "," << r;  // float rays
        }
      }
    }
  }
}

TEST(StereoRenderer, ShadowRaysDarkenOccludedRegions) {
  const camera::StereoRig rig = small_rig();
  const StereoRenderer renderer(rig, {.samples_per_pixel = 1, .jitter = false, .threads = 2});
  Scene scene;
  scene.set_ambient(0.05);
  const Eigen::Vector3d centre(0.0, 0.0, 5.0);
  const double radius = 1.0;
  scene.add_sphere(centre, radius);
  scene.add_plane({0, 0, 10}, {0, 0, -1});
  scene.commit();
  const cv::Mat white(64, 64, CV_8UC1, cv::Scalar(255));
  const Projector projector = Projector::with_camera_lens(rig.left, white);
  const StereoFrame frame = renderer.render(scene, &projector);
  int shadowed = 0;
  int lit = 0;
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 64; ++c) {
      const auto ray = rig.left.ray(Eigen::Vector2d(c, r));
      const auto hit = scene.intersect(Eigen::Vector3d::Zero(), *ray);
      ASSERT_TRUE(hit.has_value());
      if (hit->object != 1) continue;  // the plane
      // Does the segment from the plane point to the light pass through the sphere? (closed form)
      const Eigen::Vector3d P = projector.position();
      const Eigen::Vector3d d = (P - hit->point).normalized();
      const Eigen::Vector3d oc = hit->point - centre;
      const double b = oc.dot(d);
      const bool blocked = b * b - (oc.squaredNorm() - radius * radius) > 0.0 && b < 0.0;
      if (blocked) {
        ++shadowed;
        EXPECT_EQ(frame.left.cells.at<int>(r, c), -1);
        EXPECT_NEAR(frame.left.radiance.at<float>(r, c), 0.8 * 0.05, 1e-7);
      } else if (frame.left.cells.at<int>(r, c) >= 0) {
        ++lit;
        EXPECT_GT(frame.left.radiance.at<float>(r, c), 0.8 * 0.05 + 0.1);
      }
    }
  }
  EXPECT_GT(shadowed, 20);
  EXPECT_GT(lit, 200);
  // Without shadow rays the same pixels are lit.
  const StereoRenderer no_shadows(
      rig, {.samples_per_pixel = 1, .jitter = false, .shadows = false, .threads = 2});
  const StereoFrame bright = no_shadows.render(scene, &projector);
  EXPECT_GT(cv::countNonZero(bright.left.cells >= 0), cv::countNonZero(frame.left.cells >= 0) + 20);
}

TEST(StereoRenderer, SensorNoiseHasTheRequestedStandardDeviation) {
  const camera::StereoRig rig = small_rig();
  RenderOptions options{.samples_per_pixel = 1, .threads = 2};
  options.sensor.noise_sigma = 0.15;
  const StereoRenderer renderer(rig, options);
  const Scene scene = plane_scene(10.0, 1.0, 0.5);
  const StereoFrame frame = renderer.render(scene, nullptr);
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(frame.left.image, mean, stddev);
  EXPECT_NEAR(mean[0] / 255.0, 0.5, 0.01);
  EXPECT_NEAR(stddev[0] / 255.0, 0.15, 0.01);
  // Left and right noise are independent.
  cv::Mat diff;
  cv::subtract(frame.left.image, frame.right.image, diff, cv::noArray(), CV_32F);
  cv::meanStdDev(diff, mean, stddev);
  EXPECT_NEAR(stddev[0] / 255.0, 0.15 * std::sqrt(2.0), 0.015);
}

TEST(StereoRenderer, GammaAndSixteenBitOutput) {
  const camera::StereoRig rig = small_rig();
  RenderOptions options{.samples_per_pixel = 1, .threads = 1};
  options.sensor.gamma = 2.2;
  options.sensor.bit_depth = 16;
  const StereoRenderer renderer(rig, options);
  const Scene scene = plane_scene(10.0, 0.5, 0.3);
  const StereoFrame frame = renderer.render(scene, nullptr);
  ASSERT_EQ(frame.left.image.type(), CV_16UC1);
  const double expected = std::pow(0.15, 1.0 / 2.2) * 65535.0;
  EXPECT_EQ(frame.left.image.at<std::uint16_t>(10, 20), static_cast<int>(std::lround(expected)));
}

// Byte-wise equality (NaN pixels included, which cv::norm cannot compare).
bool bit_identical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const std::size_t row_bytes = a.elemSize() * static_cast<std::size_t>(a.cols);
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), row_bytes) != 0) return false;
  }
  return true;
}

void expect_bit_identical(const ViewImages& a, const ViewImages& b) {
  EXPECT_TRUE(bit_identical(a.image, b.image));
  EXPECT_TRUE(bit_identical(a.radiance, b.radiance));
  EXPECT_TRUE(bit_identical(a.depth, b.depth));
  EXPECT_TRUE(bit_identical(a.cells, b.cells));
  EXPECT_TRUE(bit_identical(a.pattern_coords, b.pattern_coords));
}

TEST(StereoRenderer, ThreadCountDoesNotChangeTheFrame) {
  const camera::StereoRig rig = small_rig();
  RenderOptions options{.samples_per_pixel = 4, .threads = 1, .seed = 5};
  options.sensor.noise_sigma = 0.1;
  const Scene scene = make_scene({.kind = SceneKind::kTissue, .grid = 64});
  const Projector projector =
      Projector::with_camera_lens(rig.left, random_binary_pattern(32, 32, 3));
  const StereoFrame one = StereoRenderer(rig, options).render(scene, &projector);
  for (int threads : {2, 3}) {
    options.threads = threads;
    const StereoFrame many = StereoRenderer(rig, options).render(scene, &projector);
    expect_bit_identical(one.left, many.left);
    expect_bit_identical(one.right, many.right);
    EXPECT_TRUE(bit_identical(one.disparity, many.disparity));
    EXPECT_TRUE(bit_identical(one.visible_right, many.visible_right));
    EXPECT_EQ(one.summary.shadow_rays, many.summary.shadow_rays);
    EXPECT_EQ(one.summary.camera_rays, many.summary.camera_rays);
    EXPECT_EQ(one.summary.truth_rays, many.summary.truth_rays);
  }
  options.seed = 6;
  const StereoFrame other = StereoRenderer(rig, options).render(scene, &projector);
  EXPECT_GT(cv::norm(one.left.image, other.left.image, cv::NORM_INF), 0.0);
}

// One parallel loop a frame: progress comes from the calling thread only, counts every row of
// the three phases (left, right, ground truth) once, increases, and ends at (total, total).
TEST(StereoRenderer, ProgressComesFromTheCallerAndCountsEveryRowOfTheThreePhases) {
  const camera::StereoRig rig = small_rig();
  const Scene scene = plane_scene(10.0, 1.0, 0.5);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::size_t> done;
  std::size_t total = 0;
  bool other_thread = false;
  const ProgressCallback progress = [&](std::size_t d, std::size_t t, std::string_view) {
    if (std::this_thread::get_id() != caller) other_thread = true;
    done.push_back(d);
    total = t;
  };
  const StereoFrame frame =
      StereoRenderer(rig, {.samples_per_pixel = 1, .threads = 3}).render(scene, nullptr, progress);
  EXPECT_FALSE(other_thread);
  EXPECT_EQ(total, 3 * static_cast<std::size_t>(rig.left.height()));
  ASSERT_FALSE(done.empty());
  EXPECT_EQ(done.back(), total);
  EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
  EXPECT_EQ(frame.left.image.rows, rig.left.height());
}

double gradient_energy(const cv::Mat& image) {
  cv::Mat f;
  image.convertTo(f, CV_32F);
  cv::Mat dx = f(cv::Rect(1, 0, f.cols - 1, f.rows)) - f(cv::Rect(0, 0, f.cols - 1, f.rows));
  return cv::norm(dx, cv::NORM_L2SQR);
}

TEST(StereoRenderer, ApertureBlursOutOfFocusDepthsOnly) {
  const camera::StereoRig rig = small_rig();
  const cv::Mat pattern = random_binary_pattern(32, 32, 11);
  const Projector projector = Projector::with_camera_lens(rig.left, pattern);
  RenderOptions sharp{.samples_per_pixel = 16, .threads = 2};
  RenderOptions blurred = sharp;
  blurred.lens.aperture_mm = 0.3;
  blurred.lens.focus_distance_mm = 5.0;
  const StereoRenderer pinhole(rig, sharp);
  const StereoRenderer thin_lens(rig, blurred);
  const Scene in_focus = plane_scene(5.0);
  const Scene far = plane_scene(15.0);
  const double e_focus_pin = gradient_energy(pinhole.render(in_focus, &projector).left.image);
  const double e_focus_lens = gradient_energy(thin_lens.render(in_focus, &projector).left.image);
  const double e_far_pin = gradient_energy(pinhole.render(far, &projector).left.image);
  const double e_far_lens = gradient_energy(thin_lens.render(far, &projector).left.image);
  EXPECT_NEAR(e_focus_lens / e_focus_pin, 1.0, 0.1);
  EXPECT_LT(e_far_lens, 0.6 * e_far_pin);
}

TEST(StereoRenderer, RejectsBadOptionsAndViewpointsInsideObjects) {
  const camera::StereoRig rig = small_rig();
  EXPECT_THROW(StereoRenderer(rig, {.samples_per_pixel = 3}), InvalidArgument);
  RenderOptions bad;
  bad.sensor.bit_depth = 12;
  EXPECT_THROW(StereoRenderer(rig, bad), InvalidArgument);
  bad = {};
  bad.sensor.noise_sigma = std::nan("");
  EXPECT_THROW(StereoRenderer(rig, bad), InvalidArgument);
  const StereoRenderer renderer(rig, {.samples_per_pixel = 1});
  Scene around;
  around.add_sphere({0, 0, 0}, 3.0);
  around.commit();
  EXPECT_THROW((void)renderer.render(around, nullptr), InvalidArgument);
  Scene behind;
  behind.add_plane({0, 0, -1}, {0, 0, -1});  // faces away: the cameras sit in the solid behind it
  behind.commit();
  EXPECT_THROW((void)renderer.render(behind, nullptr), InvalidArgument);
  Scene uncommitted;
  uncommitted.add_plane({0, 0, 10}, {0, 0, -1});
  EXPECT_THROW((void)renderer.render(uncommitted, nullptr), InvalidArgument);
  // The projector in front of the plane is fine, behind it is not.
  Scene plane = plane_scene(10.0);
  ProjectorPlacement far_behind;
  far_behind.position_mm = {0, 0, 11};
  const Projector projector =
      Projector::with_camera_lens(rig.left, random_binary_pattern(32, 32, 1), far_behind);
  EXPECT_THROW((void)renderer.render(plane, &projector), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::sim

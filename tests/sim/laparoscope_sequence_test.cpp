#include "onlinesurg/sim/laparoscope_sequence.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/testing/sequences.hpp"

namespace onlinesurg::sim {
namespace {

/// A quarter-PAL sequence (same field of view and lens), one ray per pixel, so tests stay fast.
LaparoscopeSequenceOptions small_options() {
  LaparoscopeSequenceOptions o = testing::fast_sequence(320, 256, 40, 2);
  o.noise_sigma = 0.0;
  return o;
}

/// The centroid (px) of the pixels of one part.
Eigen::Vector2d centroid(const cv::Mat& parts, LaparoscopePart part, int* count) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  *count = 0;
  for (int r = 0; r < parts.rows; ++r) {
    for (int c = 0; c < parts.cols; ++c) {
      if (parts.at<std::uint8_t>(r, c) != static_cast<int>(part)) continue;
      sum += Eigen::Vector2d(c, r);
      ++*count;
    }
  }
  return *count > 0 ? Eigen::Vector2d(sum / *count) : sum;
}

TEST(LaparoscopeSequence, RenderedTipMarkerCentroidIsTheProjectedTip) {
  LaparoscopeSequenceOptions o = small_options();
  o.tip_marker_radius_mm = 2.5;
  const LaparoscopeSequence sequence(o);
  double largest_distortion_px = 0.0;
  for (const int frame : {0, 12, 25, 39}) {
    const LaparoscopeFrame f = sequence.render(frame);
    int count = 0;
    const Eigen::Vector2d c = centroid(f.parts, LaparoscopePart::kMarker, &count);
    ASSERT_GT(count, 30) << "frame " << frame;
    EXPECT_LT((c - f.truth.tip_px).norm(), 0.5)
        << "frame " << frame << " centroid " << c.transpose() << " projected "
        << f.truth.tip_px.transpose();
    largest_distortion_px =
        std::max(largest_distortion_px, (f.truth.tip_ideal_px - f.truth.tip_px).norm());
  }
  // The lens matters at these positions: ignoring it would miss by far more than the bound.
  EXPECT_GT(largest_distortion_px, 2.0);
}

/// The instrument meshes projected with the camera model (each triangle cut into small pieces so
/// the lens's curvature is followed) and filled.
cv::Mat projected_mask(const LaparoscopeSequence& sequence, const InstrumentPosture& posture) {
  const camera::PinholeCamera& cam = sequence.camera();
  cv::Mat mask(cam.height(), cam.width(), CV_8UC1, cv::Scalar(0));
  constexpr int kPieces = 24;
  for (const TriangleMesh& mesh : sequence.instrument_meshes(posture)) {
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
      const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
      const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
      auto point = [&](int i, int j) {
        return a + (b - a) * (static_cast<double>(i) / kPieces) +
               (c - a) * (static_cast<double>(j) / kPieces);
      };
      auto fill = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                      const Eigen::Vector3d& s) {
        const auto pp = cam.project(p), pq = cam.project(q), ps = cam.project(s);
        if (!pp || !pq || !ps) return;
        // fillConvexPoly with 8 fractional bits: pixel centres are the integer coordinates.
        const cv::Point poly[3] = {
            cv::Point(std::lround((*pp)[0] * 256), std::lround((*pp)[1] * 256)),
            cv::Point(std::lround((*pq)[0] * 256), std::lround((*pq)[1] * 256)),
            cv::Point(std::lround((*ps)[0] * 256), std::lround((*ps)[1] * 256))};
        cv::fillConvexPoly(mask, poly, 3, cv::Scalar(255), cv::LINE_8, 8);
      };
      for (int i = 0; i < kPieces; ++i) {
        for (int j = 0; i + j < kPieces; ++j) {
          fill(point(i, j), point(i + 1, j), point(i, j + 1));
          if (i + j + 1 < kPieces) fill(point(i + 1, j), point(i + 1, j + 1), point(i, j + 1));
        }
      }
    }
  }
  return mask;
}

TEST(LaparoscopeSequence, MaskAgreesWithTheProjectedMesh) {
  const LaparoscopeSequence sequence(small_options());
  for (const int frame : {5, 30}) {
    const LaparoscopeFrame f = sequence.render(frame);
    const cv::Mat reference = projected_mask(sequence, f.truth.posture);
    cv::Mat grown, shrunk, band, mismatch, outside_band;
    cv::dilate(reference, grown, cv::Mat());
    cv::erode(reference, shrunk, cv::Mat());
    band = grown & ~shrunk;
    cv::bitwise_xor(f.mask, reference, mismatch);
    outside_band = mismatch & ~band;
    const int area = cv::countNonZero(reference);
    ASSERT_GT(area, 1000) << "frame " << frame;
    // Pixels off by more than one pixel from the projected outline: none.
    EXPECT_EQ(cv::countNonZero(outside_band), 0) << "frame " << frame;
    // On the outline, about every second pixel is decided either way (a pixel centre a fraction
    // of a pixel inside or outside); the band is about three pixels wide.
    EXPECT_LT(cv::countNonZero(mismatch), 0.25 * cv::countNonZero(band)) << "frame " << frame;
  }
}

/// Depth-ordered reference of both instruments' masks: every mesh triangle cut into small pieces
/// (following the lens's curvature), each piece projected with the camera model and filled by
/// pixel-centre inclusion with its depth interpolated; per pixel the nearer instrument wins.
/// Returns {tracked, second} masks (255 where that instrument is the nearest).
std::pair<cv::Mat, cv::Mat> depth_ordered_masks(const LaparoscopeSequence& sequence,
                                                const InstrumentPosture& tracked,
                                                const InstrumentPosture& second) {
  const camera::PinholeCamera& cam = sequence.camera();
  const int w = cam.width(), h = cam.height();
  cv::Mat depth(h, w, CV_64FC1, cv::Scalar(std::numeric_limits<double>::infinity()));
  cv::Mat owner(h, w, CV_8UC1, cv::Scalar(0));
  constexpr int kPieces = 24;
  auto fill = [&](const Eigen::Vector3d* p, std::uint8_t label) {
    Eigen::Vector2d q[3];
    for (int k = 0; k < 3; ++k) {
      const auto x = cam.project(p[k]);
      if (!x) return;
      q[k] = *x;
    }
    const double area =
        (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x();
    if (std::abs(area) < 1e-12) return;
    const int c0 =
        std::max(0, static_cast<int>(std::ceil(std::min({q[0].x(), q[1].x(), q[2].x()}))));
    const int c1 =
        std::min(w - 1, static_cast<int>(std::floor(std::max({q[0].x(), q[1].x(), q[2].x()}))));
    const int r0 =
        std::max(0, static_cast<int>(std::ceil(std::min({q[0].y(), q[1].y(), q[2].y()}))));
    const int r1 =
        std::min(h - 1, static_cast<int>(std::floor(std::max({q[0].y(), q[1].y(), q[2].y()}))));
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const Eigen::Vector2d x(c, r);
        auto edge = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
          return ((b - a).x() * (x - a).y() - (b - a).y() * (x - a).x()) / area;
        };
        const double b0 = edge(q[1], q[2]), b1 = edge(q[2], q[0]), b2 = edge(q[0], q[1]);
        if (b0 < 0.0 || b1 < 0.0 || b2 < 0.0) continue;
        const double d = b0 * p[0].norm() + b1 * p[1].norm() + b2 * p[2].norm();
        if (d < depth.at<double>(r, c)) {
          depth.at<double>(r, c) = d;
          owner.at<std::uint8_t>(r, c) = label;
        }
      }
    }
  };
  auto rasterise = [&](const std::vector<TriangleMesh>& meshes, std::uint8_t label) {
    for (const TriangleMesh& mesh : meshes) {
      for (const Eigen::Vector3i& t : mesh.triangles) {
        const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
        const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
        const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
        auto point = [&](int i, int j) {
          return Eigen::Vector3d(a + (b - a) * (static_cast<double>(i) / kPieces) +
                                 (c - a) * (static_cast<double>(j) / kPieces));
        };
        for (int i = 0; i < kPieces; ++i) {
          for (int j = 0; i + j < kPieces; ++j) {
            const Eigen::Vector3d lower[3] = {point(i, j), point(i + 1, j), point(i, j + 1)};
            fill(lower, label);
            if (i + j + 1 < kPieces) {
              const Eigen::Vector3d upper[3] = {point(i + 1, j), point(i + 1, j + 1),
                                                point(i, j + 1)};
              fill(upper, label);
            }
          }
        }
      }
    }
  };
  rasterise(sequence.instrument_meshes(tracked), 1);
  rasterise(sequence.second_instrument_meshes(second), 2);
  return {owner == 1, owner == 2};
}

/// Pixels of `rendered` that differ from `reference`: {outside its one-pixel outline band, in
/// total, the band's size}.
std::array<int, 3> mask_mismatch(const cv::Mat& rendered, const cv::Mat& reference) {
  cv::Mat grown, shrunk, mismatch;
  cv::dilate(reference, grown, cv::Mat());
  cv::erode(reference, shrunk, cv::Mat());
  const cv::Mat band = grown & ~shrunk;
  cv::bitwise_xor(rendered, reference, mismatch);
  return {cv::countNonZero(mismatch & ~band), cv::countNonZero(mismatch), cv::countNonZero(band)};
}

LaparoscopeSequenceOptions crossing_options() {
  LaparoscopeSequenceOptions o = small_options();
  o.second_instrument = SecondInstrument{};
  return o;
}

TEST(LaparoscopeSequence, SecondInstrumentMasksAgreeWithTheDepthOrderedProjection) {
  const LaparoscopeSequence sequence(crossing_options());
  const auto crossings = sequence.crossing_intervals();
  ASSERT_EQ(crossings.size(), 1u);
  const int middle = (crossings[0].first + crossings[0].second) / 2;
  for (const int frame : {2, middle}) {
    const LaparoscopeFrame f = sequence.render(frame);
    ASSERT_TRUE(f.truth.second_posture.has_value());
    const auto [tracked, second] =
        depth_ordered_masks(sequence, f.truth.posture, *f.truth.second_posture);
    ASSERT_GT(cv::countNonZero(tracked), 1000) << "frame " << frame;
    ASSERT_GT(cv::countNonZero(second), 1000) << "frame " << frame;
    for (const auto& [rendered, reference] :
         {std::pair{f.mask, tracked}, {f.second_mask, second}}) {
      const auto [outside, total, band] = mask_mismatch(rendered, reference);
      EXPECT_EQ(outside, 0) << "frame " << frame;
      EXPECT_LT(total, 0.25 * band) << "frame " << frame;
    }
  }
  // At the crossing the second instrument hides part of the tracked one: the tracked mask is
  // the tracked mesh's projection without those pixels.
  const LaparoscopeFrame f = sequence.render(middle);
  const cv::Mat alone = projected_mask(sequence, f.truth.posture);
  EXPECT_GT(cv::countNonZero(alone & f.second_mask), 100);
  EXPECT_EQ(cv::countNonZero(f.mask & f.second_mask), 0);
}

TEST(LaparoscopeSequence, SecondInstrumentCrossesTheTipOnce) {
  const LaparoscopeSequence sequence(crossing_options());
  const auto crossings = sequence.crossing_intervals();
  ASSERT_EQ(crossings.size(), 1u);
  EXPECT_EQ(sequence.occluded_intervals(), crossings);  // no fold
  // Hidden around the middle of the sequence for a few frames, visible at both ends.
  EXPECT_GT(crossings[0].first, 5);
  EXPECT_LT(crossings[0].second, sequence.size() - 5);
  EXPECT_GE(crossings[0].second - crossings[0].first, 2);
  EXPECT_TRUE(sequence.truth(0).visible);
  EXPECT_TRUE(sequence.truth(sequence.size() - 1).visible);
  // The truth's ray cast agrees with the rendered part at the tip pixel.
  for (const int frame : {crossings[0].first - 3, (crossings[0].first + crossings[0].second) / 2,
                          crossings[0].second + 3}) {
    const LaparoscopeFrame f = sequence.render(frame);
    const int part = f.parts.at<std::uint8_t>(static_cast<int>(std::lround(f.truth.tip_px.y())),
                                              static_cast<int>(std::lround(f.truth.tip_px.x())));
    const bool second = part >= static_cast<int>(LaparoscopePart::kSecondShaft);
    EXPECT_EQ(second, f.truth.occluded_by_instrument) << "frame " << frame;
    EXPECT_EQ(f.truth.visible, !f.truth.occluded_by_instrument) << "frame " << frame;
  }
  // The two instruments never interpenetrate over a whole 250-frame sequence (the truth only):
  // each one's shaft axis (distal end to trocar, sampled every 0.5 mm) stays more than 2r from
  // the other's, and the other's wrist and jaw vertices more than r from it.
  LaparoscopeSequenceOptions long_options = crossing_options();
  long_options.frames = 250;
  const LaparoscopeSequence whole(long_options);
  const SecondInstrument& s = *whole.options().second_instrument;
  const double r = whole.options().instrument.shaft_radius_mm;
  auto segment_distance = [](const Eigen::Vector3d& x, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b) {
    const double u = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    return (x - (a + u * (b - a))).norm();
  };
  double closest_axes = 1e9, closest_parts = 1e9;
  for (int frame = 0; frame < whole.size(); ++frame) {
    const LaparoscopeTruth& t = whole.truth(frame);
    const Eigen::Vector3d e1 = t.distal_end_mm, c1 = whole.options().motion.trocar_mm;
    const Eigen::Vector3d e2 =
        t.second_posture->T_C_M * Eigen::Vector3d(0, 0, whole.options().instrument.shaft_length_mm);
    const Eigen::Vector3d c2 = s.trocar_mm;
    for (double u = 0.0; u <= 1.0; u += 0.5 / (c1 - e1).norm())
      closest_axes = std::min(closest_axes, segment_distance(e1 + u * (c1 - e1), e2, c2));
    const auto tracked = whole.instrument_meshes(t.posture);
    const auto second = whole.second_instrument_meshes(*t.second_posture);
    for (std::size_t m = 1; m < 4; ++m) {
      for (const auto& v : tracked[m].vertices)
        closest_parts = std::min(closest_parts, segment_distance(v.cast<double>(), e2, c2));
      for (const auto& v : second[m].vertices)
        closest_parts = std::min(closest_parts, segment_distance(v.cast<double>(), e1, c1));
    }
  }
  std::printf("closest approach: axes %.1f mm, wrist/jaws to the other axis %.1f mm\n",
              closest_axes, closest_parts);
  EXPECT_GT(closest_axes, 2.0 * r);
  EXPECT_GT(closest_parts, r);
}

/// SecondInstrument::crossing_angle_deg: at the middle of the crossing the two shafts' image
/// directions (each shaft's distal end and a point 10 mm up its axis, projected by the ideal
/// camera) differ by the angle asked for; the trocar (where the shaft mesh's proximal cap puts it,
/// 2r before it) keeps the default trocar's distance from the line-of-sight point and its
/// elevation towards the camera; and the X-crossing of the tracking tests (90°, the shaft reaching
/// 15 mm beyond) never brings the two shaft axes within 2r.
TEST(LaparoscopeSequence, CrossingAngleTurnsTheSecondTrocar) {
  const double r = LaparoscopeSequenceOptions{}.instrument.shaft_radius_mm;
  for (const double angle : {60.0, 90.0, 120.0}) {
    LaparoscopeSequenceOptions o = crossing_options();
    o.second_instrument->crossing_angle_deg = angle;
    o.second_instrument->reach_mm = 15.0;
    o.second_instrument->offset_mm = 20.0;
    o.second_instrument->crossing_s = 1.2;
    const LaparoscopeSequence sequence(o);
    const camera::PinholeCamera& lens = sequence.camera();
    const camera::PinholeCamera ideal(lens.width(), lens.height(), lens.intrinsics());
    const LaparoscopeTruth& t = sequence.truth(o.frames / 2);  // crossing_at 0.5
    ASSERT_TRUE(t.second_posture.has_value());
    const double L = o.instrument.shaft_length_mm;
    auto image_angle = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      const Eigen::Vector2d d =
          ideal.ideal_pixel(b.head<2>() / b.z()) - ideal.ideal_pixel(a.head<2>() / a.z());
      return std::atan2(d.y(), d.x());
    };
    const Eigen::Vector3d e2 = t.second_posture->T_C_M * Eigen::Vector3d(0, 0, L);
    const Eigen::Vector3d up2 = t.second_posture->T_C_M * Eigen::Vector3d(0, 0, L - 10.0);
    const double measured = std::remainder(
        image_angle(e2, up2) - image_angle(t.distal_end_mm, t.distal_end_mm + 10.0 * t.direction),
        2.0 * std::numbers::pi);
    EXPECT_NEAR(measured * 180.0 / std::numbers::pi, angle, 0.5) << angle;
    // The trocar: 2r beyond the proximal cap along the axis.
    const TriangleMesh shaft = sequence.second_instrument_meshes(*t.second_posture)[0];
    double z0 = 1e9;
    const Eigen::Isometry3d M_C = t.second_posture->T_C_M.inverse();
    for (const auto& v : shaft.vertices) z0 = std::min(z0, (M_C * v.cast<double>()).z());
    const Eigen::Vector3d trocar = t.second_posture->T_C_M * Eigen::Vector3d(0, 0, z0 + 2.0 * r);
    const Eigen::Vector3d p = o.second_instrument->depth_fraction * t.tip_mm;
    const Eigen::Vector3d sight = p.normalized(), v0 = SecondInstrument{}.trocar_mm - p;
    EXPECT_NEAR((trocar - p).norm(), v0.norm(), 1e-3) << angle;
    EXPECT_NEAR((trocar - p).dot(sight), v0.dot(sight), 1e-3) << angle;
    if (angle != 90.0) continue;
    double closest = 1e9;
    for (int frame = 0; frame < sequence.size(); ++frame) {
      const LaparoscopeTruth& f = sequence.truth(frame);
      const Eigen::Vector3d a = f.second_posture->T_C_M * Eigen::Vector3d(0, 0, L);
      const Eigen::Vector3d c1 = o.motion.trocar_mm;
      for (double u = 0.0; u <= 1.0; u += 0.5 / (c1 - f.distal_end_mm).norm()) {
        const Eigen::Vector3d x = f.distal_end_mm + u * (c1 - f.distal_end_mm);
        const double w = std::clamp((x - a).dot(trocar - a) / (trocar - a).squaredNorm(), 0.0, 1.0);
        closest = std::min(closest, (x - (a + w * (trocar - a))).norm());
      }
    }
    std::printf("X-crossing: closest approach of the shaft axes %.1f mm\n", closest);
    EXPECT_GT(closest, 2.0 * r);
  }
}

/// No ray slips between two triangles: the tissue fills the view, so every pixel-centre ray hits
/// something, and along the image's anti-diagonal through the principal point (whose rays lie in
/// the plane x + y = 0 of the tissue grid's central diagonal edges) every pixel amid tissue
/// agrees with the mean of its row neighbours to 25 grey levels (no noise; a ray that
/// misses renders 0 against ~60-100). Both with the cached tissue and the scene rebuilt per frame.
TEST(LaparoscopeSequence, NoRaySlipsThroughSharedEdges) {
  for (const bool cached : {true, false}) {
    LaparoscopeSequenceOptions o = small_options();
    o.cache_tissue = cached;
    const LaparoscopeSequence sequence(o);
    const LaparoscopeFrame f = sequence.render(0);
    EXPECT_EQ(cv::countNonZero(f.parts == static_cast<int>(LaparoscopePart::kNone)), 0) << cached;
    const int sum = (o.width - 1 + o.height - 1) / 2;  // c + r on the anti-diagonal
    ASSERT_EQ(2 * sum, o.width - 1 + o.height - 1);
    cv::Mat grey;
    cv::cvtColor(f.image, grey, cv::COLOR_BGR2GRAY);
    const auto tissue = static_cast<std::uint8_t>(LaparoscopePart::kTissue);
    int checked = 0, outliers = 0;
    for (int r = 1; r + 1 < o.height; ++r) {
      const int c = sum - r;
      if (c < 1 || c + 1 >= o.width) continue;
      bool flat = true;  // the 8 neighbours are tissue (the pixel itself may have missed)
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          if (dr != 0 || dc != 0) flat = flat && f.parts.at<std::uint8_t>(r + dr, c + dc) == tissue;
        }
      }
      if (!flat) continue;
      ++checked;
      const double mean = 0.5 * (grey.at<std::uint8_t>(r, c - 1) + grey.at<std::uint8_t>(r, c + 1));
      if (std::abs(grey.at<std::uint8_t>(r, c) - mean) > 25.0) ++outliers;
    }
    EXPECT_GT(checked, 80) << cached;
    EXPECT_EQ(outliers, 0) << cached;
  }
}

TEST(LaparoscopeSequence, TipProjectionHoldsWithTheSecondInstrument) {
  LaparoscopeSequenceOptions o = crossing_options();
  o.tip_marker_radius_mm = 2.5;
  const LaparoscopeSequence sequence(o);
  for (const int frame : {0, 8, 31, 39}) {
    const LaparoscopeFrame f = sequence.render(frame);
    ASSERT_FALSE(f.truth.occluded) << "frame " << frame;
    int count = 0;
    const Eigen::Vector2d c = centroid(f.parts, LaparoscopePart::kMarker, &count);
    ASSERT_GT(count, 30) << "frame " << frame;
    EXPECT_LT((c - f.truth.tip_px).norm(), 0.5) << "frame " << frame;
    EXPECT_GT(cv::countNonZero(f.second_mask), 500) << "frame " << frame;
  }
}

/// The tissue's acceleration structure built once and instanced per frame renders the bytes of
/// the scene rebuilt per frame: scripted frames (blur sub-frames, fold, second instrument) and a
/// caller-posed view from a moved laparoscope.
TEST(LaparoscopeSequence, CachedTissueRendersTheSameBytes) {
  LaparoscopeSequenceOptions cached = crossing_options();
  cached.frames = 6;
  cached.effects.motion_blur_subframes = 3;
  cached.effects.occlusion = true;
  cached.samples_per_side = 2;
  cached.noise_sigma = 2.0;
  LaparoscopeSequenceOptions fresh = cached;
  fresh.cache_tissue = false;
  const LaparoscopeSequence a(cached), b(fresh);
  auto expect_same = [](const LaparoscopeFrame& x, const LaparoscopeFrame& y, const char* what) {
    EXPECT_EQ(cv::norm(x.image, y.image, cv::NORM_INF), 0.0) << what;
    EXPECT_EQ(cv::norm(x.parts, y.parts, cv::NORM_INF), 0.0) << what;
    EXPECT_EQ(x.rays, y.rays) << what;
  };
  for (const int frame : {0, 3}) expect_same(a.render(frame), b.render(frame), "render");
  LaparoscopeView view;
  view.time_s = 0.12;
  view.posture = a.truth(2).posture;
  view.second = a.truth(4).second_posture;
  view.T_W_C.linear() =
      Eigen::AngleAxisd(0.08, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()).matrix();
  view.T_W_C.translation() = Eigen::Vector3d(6.0, -4.0, 3.0);
  expect_same(a.render_view(view), b.render_view(view), "render_view");
}

TEST(LaparoscopeSequence, TruthFollowsTheRobotChainAndTheTrocar) {
  const LaparoscopeSequence sequence(small_options());
  const robot::InstrumentGeometry& g = sequence.options().instrument;
  for (int frame = 0; frame < sequence.size(); frame += 7) {
    const LaparoscopeTruth& t = sequence.truth(frame);
    // The distal end lies L along z_M from the mount; the shaft axis points to the trocar.
    const Eigen::Vector3d e = t.posture.T_C_M * Eigen::Vector3d(0, 0, g.shaft_length_mm);
    EXPECT_LT((e - t.distal_end_mm).norm(), 1e-9);
    const Eigen::Vector3d to_trocar = (sequence.options().motion.trocar_mm - e).normalized();
    EXPECT_GT(to_trocar.dot(t.direction), 1.0 - 1e-9);
    // The tip is within wrist + jaw length of the distal end, in front of it.
    const double reach = (t.tip_mm - t.distal_end_mm).norm();
    EXPECT_LE(reach, g.wrist_length_mm + 0.5 * g.jaw_length_mm + 1e-9);
    EXPECT_GT(reach, 0.5 * g.jaw_length_mm - g.wrist_length_mm - 1e-9);
    // The prediction is off by the calibration error, never exactly right.
    EXPECT_GT((t.predicted_tip_mm - t.tip_mm).norm(), 0.5);
  }
}

TEST(LaparoscopeSequence, TissueFoldHidesTheTipOnce) {
  LaparoscopeSequenceOptions o = small_options();
  o.effects.occlusion = true;
  const LaparoscopeSequence sequence(o);
  const auto intervals = sequence.occluded_intervals();
  ASSERT_EQ(intervals.size(), 1u);
  const int middle = (intervals[0].first + intervals[0].second) / 2;
  EXPECT_FALSE(sequence.truth(middle).visible);
  const LaparoscopeFrame f = sequence.render(middle);
  const Eigen::Vector2d tip = f.truth.tip_px;
  EXPECT_EQ(f.parts.at<std::uint8_t>(static_cast<int>(std::lround(tip.y())),
                                     static_cast<int>(std::lround(tip.x()))),
            static_cast<int>(LaparoscopePart::kOccluder));
  EXPECT_TRUE(sequence.truth(0).visible);
}

TEST(LaparoscopeSequence, EffectsChangeTheImageNotTheTruth) {
  LaparoscopeSequenceOptions plain = small_options();
  plain.frames = 3;
  LaparoscopeSequenceOptions blur = plain;
  blur.effects.motion_blur_subframes = 4;
  LaparoscopeSequenceOptions smoke = plain;
  smoke.effects.smoke = 0.5;
  const LaparoscopeFrame a = LaparoscopeSequence(plain).render(1);
  const LaparoscopeFrame b = LaparoscopeSequence(blur).render(1);
  const LaparoscopeFrame c = LaparoscopeSequence(smoke).render(1);
  EXPECT_EQ(a.truth.tip_px, b.truth.tip_px);
  EXPECT_EQ(cv::countNonZero(a.mask != b.mask), 0);
  EXPECT_GT(cv::norm(a.image, b.image, cv::NORM_L1) / a.image.total(), 0.05);
  // Smoke lowers the contrast: the grey-level spread shrinks.
  cv::Mat ga, gc;
  cv::cvtColor(a.image, ga, cv::COLOR_BGR2GRAY);
  cv::cvtColor(c.image, gc, cv::COLOR_BGR2GRAY);
  cv::Scalar ma, sa, mc, sc;
  cv::meanStdDev(ga, ma, sa);
  cv::meanStdDev(gc, mc, sc);
  EXPECT_LT(sc[0], 0.8 * sa[0]);
  EXPECT_EQ(b.rays, 5u * 320u * 256u);  // 4 sub-frames and the truth pass
}

TEST(LaparoscopeSequence, InvalidOptionsThrow) {
  LaparoscopeSequenceOptions o = small_options();
  o.effects.motion_blur_subframes = 0;
  EXPECT_THROW(LaparoscopeSequence{o}, InvalidArgument);
  o = small_options();
  o.effects.smoke = 1.0;
  EXPECT_THROW(LaparoscopeSequence{o}, InvalidArgument);
  o = small_options();
  o.distortion.k1 = -2.0;  // folds over inside the image
  EXPECT_THROW(LaparoscopeSequence{o}, InvalidArgument);
  o = crossing_options();
  o.second_instrument->depth_fraction = 1.0;  // at the tip: it would pass through the jaws
  EXPECT_THROW(LaparoscopeSequence{o}, InvalidArgument);
  o = crossing_options();
  o.second_instrument->crossing_s = 0.0;
  EXPECT_THROW(LaparoscopeSequence{o}, InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::sim

#include "onlinesurg/sim/laparoscope_sequence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::sim {
namespace {

/// A quarter-PAL sequence (same field of view and lens), one ray per pixel, so tests stay fast.
LaparoscopeSequenceOptions small_options() {
  LaparoscopeSequenceOptions o;
  o.width = 320;
  o.height = 256;
  o.frames = 40;
  o.samples_per_side = 1;
  o.noise_sigma = 0.0;
  o.threads = 2;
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
}

}  // namespace
}  // namespace onlinesurg::sim

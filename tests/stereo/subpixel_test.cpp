// Sub-pixel disparity (refinement.hpp): the fits against their closed forms, and the whole
// pipeline on a slanted plane rendered from a continuous texture at an exactly known sub-pixel
// disparity ramp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/refinement.hpp"

namespace onlinesurg::stereo {
namespace {

/// A 1×n volume whose pixel x has cost f(d) (rounded) at every label d.
template <typename F>
CostVolume costs_1d(int n, int labels, F f) {
  CostVolume v(n, 1, labels);
  for (int x = 0; x < n; ++x)
    for (int d = 0; d < labels; ++d) v.at(x, 0, d) = static_cast<int16_t>(std::lround(f(x, d)));
  return v;
}

TEST(SubpixelDisparity, EquiangularExactOnVShapedCosts) {
  // c(d) = 100 |d - t| + 50: the V fit recovers t exactly (up to the rounding of 100·|…|).
  const double truth[] = {5.0, 5.25, 5.4, 4.7, 5.5};
  const auto f = [&](int x, int d) { return 100.0 * std::abs(d - truth[x]) + 50.0; };
  const CostVolume v = costs_1d(5, 10, f);
  const std::vector<int> labels = {5, 5, 5, 5, 5};
  const cv::Mat out = subpixel_disparity(v, labels, {SubpixelFit::kEquiangular, 0});
  for (int x = 0; x < 5; ++x) EXPECT_NEAR(out.at<float>(0, x), truth[x], 1e-6) << x;
}

TEST(SubpixelDisparity, ParabolaExactOnQuadraticCosts) {
  const double truth[] = {5.0, 5.3, 4.6, 5.45};
  const auto f = [&](int x, int d) { return 400.0 * (d - truth[x]) * (d - truth[x]) + 10.0; };
  // Integer costs: 400 (d - t)² rounds to within 0.5, δ within ~0.5 / 800 of t.
  const CostVolume v = costs_1d(4, 10, f);
  const cv::Mat out = subpixel_disparity(v, {5, 5, 5, 5}, {SubpixelFit::kParabola, 0});
  for (int x = 0; x < 4; ++x) EXPECT_NEAR(out.at<float>(0, x), truth[x], 2e-3) << x;
  // The V fit on a parabola is biased towards the integer (its δ is smaller), so the two differ.
  const cv::Mat v_fit = subpixel_disparity(v, {5, 5, 5, 5}, {SubpixelFit::kEquiangular, 0});
  EXPECT_GT(std::abs(v_fit.at<float>(0, 1) - 5.3f), 0.05);
}

TEST(SubpixelDisparity, EdgesClampsAndFlatCostsKeepTheLabel) {
  // x=0: label 0 (no left neighbour); x=1: last label; x=2: flat costs; x=3: c₀ a maximum;
  // x=4: c₀ above c₋ (the optimiser moved off the data minimum): clamped to -0.5.
  CostVolume v(5, 1, 6);
  const int16_t rows[5][6] = {{0, 9, 9, 9, 9, 9},
                              {9, 9, 9, 9, 5, 0},
                              {7, 7, 7, 7, 7, 7},
                              {9, 9, 1, 9, 1, 9},
                              {9, 0, 4, 9, 9, 9}};
  for (int x = 0; x < 5; ++x)
    for (int d = 0; d < 6; ++d) v.at(x, 0, d) = rows[x][d];
  const std::vector<int> labels = {0, 5, 3, 3, 2};
  for (const SubpixelFit fit : {SubpixelFit::kParabola, SubpixelFit::kEquiangular}) {
    const cv::Mat out = subpixel_disparity(v, labels, {fit, 0});
    EXPECT_FLOAT_EQ(out.at<float>(0, 0), 0.0f);
    EXPECT_FLOAT_EQ(out.at<float>(0, 1), 5.0f);
    EXPECT_FLOAT_EQ(out.at<float>(0, 2), 3.0f);
    EXPECT_FLOAT_EQ(out.at<float>(0, 3), 3.0f);
    EXPECT_FLOAT_EQ(out.at<float>(0, 4), 1.5f) << to_string(fit);
  }
  const cv::Mat none = subpixel_disparity(v, labels, {SubpixelFit::kNone, 0});
  for (int x = 0; x < 5; ++x) EXPECT_FLOAT_EQ(none.at<float>(0, x), static_cast<float>(labels[x]));
}

TEST(SubpixelDisparity, WindowSumsTheNeighboursCosts) {
  // 3×1 pixels with V costs at t = 5.2, 5.4, 5.0: with r = 1 the middle pixel fits the sum of all
  // three (a V of slope 300 whose δ is the mean 0.2), the border pixels the sum of two.
  const double truth[] = {5.2, 5.4, 5.0};
  const CostVolume v =
      costs_1d(3, 10, [&](int x, int d) { return 100.0 * std::abs(d - truth[x]); });
  const cv::Mat out = subpixel_disparity(v, {5, 5, 5}, {SubpixelFit::kEquiangular, 1});
  EXPECT_NEAR(out.at<float>(0, 1), 5.2, 1e-6);
  EXPECT_NEAR(out.at<float>(0, 0), 5.3, 1e-6);
  EXPECT_NEAR(out.at<float>(0, 2), 5.2, 1e-6);
}

TEST(SubpixelDisparity, WindowLeavesOutOtherSurfaces) {
  // Pixel 1 (label 5, V at 5.2) between pixel 0 at label 7 (another surface: left out) and pixel 2
  // at label 6 (within 1: summed at pixel 1's labels 4, 5, 6).
  const double truth[] = {7.0, 5.2, 5.4};
  const CostVolume v =
      costs_1d(3, 10, [&](int x, int d) { return 100.0 * std::abs(d - truth[x]) + 7 * x * d; });
  const cv::Mat out = subpixel_disparity(v, {7, 5, 6}, {SubpixelFit::kEquiangular, 1});
  // Summed costs of pixels 1 and 2 at labels 4, 5, 6: (120 + 28 + 140 + 56, 20 + 35 + 40 + 70,
  // 80 + 42 + 60 + 84) = (344, 165, 266): δ = (344 - 266) / (2 · 179).
  EXPECT_NEAR(out.at<float>(0, 1), 5.0 + 78.0 / 358.0, 1e-5);
}

TEST(SubpixelDisparity, RefusesBadInput) {
  const CostVolume v(3, 1, 4);
  EXPECT_THROW((void)subpixel_disparity(v, {1, 1}, {}), InvalidArgument);
  EXPECT_THROW((void)subpixel_disparity(v, {1, 4, 1}, {}), InvalidArgument);
  EXPECT_THROW((void)subpixel_disparity(v, {1, 1, 1}, {SubpixelFit::kParabola, 6}),
               InvalidArgument);
  EXPECT_EQ(parse_subpixel_fit(to_string(SubpixelFit::kParabola)), SubpixelFit::kParabola);
  EXPECT_THROW((void)parse_subpixel_fit("cubic"), InvalidArgument);
}

/// Band-limited random texture: 128 + Σ a_k cos(2π (u_k x + v_k y) + φ_k), evaluated exactly at
/// any real position (no interpolation of a sampled image in the warp).
class Texture {
 public:
  explicit Texture(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> freq(1.0 / 14, 1.0 / 3.5),
        angle(0, 2 * std::numbers::pi);
    for (int k = 0; k < 40; ++k) {
      const double f = freq(rng), a = angle(rng);
      waves_.push_back({f * std::cos(a), f * std::sin(a), angle(rng)});
    }
  }
  [[nodiscard]] double operator()(double x, double y) const {
    double s = 0;
    for (const Wave& w : waves_)
      s += std::cos(2 * std::numbers::pi * (w.u * x + w.v * y) + w.phase);
    return std::clamp(128.0 + 14.0 * s, 0.0, 255.0);
  }

 private:
  struct Wave {
    double u, v, phase;
  };
  std::vector<Wave> waves_;
};

/// Slanted plane d(x, y) = d0 + a x + b y in left pixels. Left (x, y) = T(x, y); the right pixel
/// x_r sees the left point x with x - d(x, y) = x_r, i.e. x = (x_r + d0 + b y) / (1 - a).
struct SlantedPlane {
  int width = 140, height = 90;
  double d0 = 9.0, a = 0.045, b = 0.035;
  [[nodiscard]] double disparity(int x, int y) const { return d0 + a * x + b * y; }
};

StereoInput render(const SlantedPlane& s, const Texture& t) {
  StereoInput in{cv::Mat(s.height, s.width, CV_8UC1), cv::Mat(s.height, s.width, CV_8UC1), {}};
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      in.left.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(t(x, y));
      in.right.at<uint8_t>(y, x) =
          cv::saturate_cast<uint8_t>(t((x + s.d0 + s.b * y) / (1 - s.a), y));
    }
  }
  return in;
}

/// RMS of the pipeline's disparity against the plane over the interior (4 px from the borders
/// and right of the largest disparity, where both images see the surface), and the share of
/// those pixels that are valid.
std::pair<double, double> plane_rms(const SlantedPlane& s, const cv::Mat& disparity) {
  double sq = 0;
  int valid = 0, total = 0;
  const int x0 = static_cast<int>(std::ceil(s.disparity(s.width, s.height))) + 4;
  for (int y = 4; y < s.height - 4; ++y) {
    for (int x = x0; x < s.width - 4; ++x) {
      ++total;
      const float d = disparity.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      sq += (d - s.disparity(x, y)) * (d - s.disparity(x, y));
      ++valid;
    }
  }
  return {std::sqrt(sq / valid), static_cast<double>(valid) / total};
}

TEST(SubpixelDisparity, PipelineRecoversSlantedPlane) {
  const SlantedPlane plane;
  const StereoInput in = render(plane, Texture(7));
  StereoOptions o;
  o.cost.num_disparities = 32;
  const auto run = [&](SubpixelFit fit) {
    o.refinement.subpixel.fit = fit;
    const StereoResult r = compute_disparity(in, o);
    return plane_rms(plane, r.disparity);
  };
  const auto [rms_v, valid_v] = run(SubpixelFit::kEquiangular);
  const auto [rms_p, valid_p] = run(SubpixelFit::kParabola);
  const auto [rms_none, valid_none] = run(SubpixelFit::kNone);
  RecordProperty("rms_equiangular_px", std::to_string(rms_v));
  RecordProperty("rms_parabola_px", std::to_string(rms_p));
  RecordProperty("rms_integer_px", std::to_string(rms_none));
  std::printf(
      "slanted plane RMS: equiangular %.3f px (%.1f %% valid), parabola %.3f px, integer "
      "%.3f px\n",
      rms_v, 100 * valid_v, rms_p, rms_none);
  // Integer labels on a ramp: uniform rounding error, 1/√12 = 0.289 px.
  EXPECT_NEAR(rms_none, 1 / std::sqrt(12.0), 0.04);
  EXPECT_LT(rms_v, 0.08);  // the default (measured 0.045 px)
  EXPECT_LT(rms_p, 0.12);  // measured 0.078 px
  EXPECT_GT(valid_v, 0.98);
  EXPECT_GT(valid_none, 0.98);
}

}  // namespace
}  // namespace onlinesurg::stereo

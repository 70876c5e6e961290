#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <random>

#include "onlinesurg/control/cut_simulation.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/path.hpp"
#include "onlinesurg/control/predictor.hpp"
#include "onlinesurg/control/tremor_filter.hpp"
#include "onlinesurg/core/error.hpp"

// GCC flags malloc/free inside replaced global new/delete as mismatched; they are matched here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Counting allocator: every global operator new in this test binary is counted while `g_counting`.
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
// The nothrow forms too (std::stable_sort's temporary buffer, e.g. in Ceres), so that every
// allocation of this binary is matched with this delete.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return ::operator new(size, tag);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace onlinesurg::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;

TEST(PlanarPath, CircleCurvatureAndTangent) {
  // Counter-clockwise circle of radius 20: κ = +1/20, tangent angle = φ + π/2.
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= 200; ++i) {
    const double phi = kPi * i / 200.0;
    pts.emplace_back(20 * std::cos(phi), 20 * std::sin(phi));
  }
  const PlanarPath path(pts);
  EXPECT_NEAR(path.length(), 20 * kPi, 1e-2);
  for (double r : {10.0, 30.0, 50.0}) {
    const PathPoint p = path.evaluate(r);
    const double phi = std::atan2(p.position.y(), p.position.x());
    EXPECT_NEAR(p.position.norm(), 20.0, 1e-5);
    EXPECT_NEAR(p.curvature(), 1.0 / 20.0, 1e-4);
    EXPECT_NEAR(wrap_angle(p.tangent_angle() - phi - kPi / 2), 0.0, 1e-5);
  }
}

TEST(PlanarPath, SineCurvatureMatchesGraphFormula) {
  // (A.11) κ = y''/(1 + y'²)^{3/2} for the graph y = A sin(kx).
  const PlanarPath path = make_sine_path(7.0, 60.0, 120.0, 481);
  const double k = 2 * kPi / 60.0;
  for (double x : {7.0, 15.0, 31.0, 50.0}) {
    const double r = path.closest({x, 7.0 * std::sin(k * x)});
    const PathPoint p = path.evaluate(r);
    const double xx = p.position.x();
    const double yp = 7 * k * std::cos(k * xx), ypp = -7 * k * k * std::sin(k * xx);
    EXPECT_NEAR(p.curvature(), ypp / std::pow(1 + yp * yp, 1.5), 2e-4) << x;
  }
}

TEST(PlanarPath, ClosestPointMatchesBruteForce) {
  const PlanarPath path = make_sine_path();
  for (const Eigen::Vector2d& q :
       {Eigen::Vector2d(10, 3), Eigen::Vector2d(47, -9), Eigen::Vector2d(90, 0.5),
        Eigen::Vector2d(-5, 1), Eigen::Vector2d(30, 12)}) {
    double best = INFINITY, best_r = 0;
    for (int i = 0; i <= 200000; ++i) {
      const double r = path.length() * i / 200000.0;
      const double d = (path.evaluate(r).position - q).norm();
      if (d < best) best = d, best_r = r;
    }
    const double r = path.closest(q);
    EXPECT_NEAR((path.evaluate(r).position - q).norm(), best, 1e-6) << q.transpose();
    EXPECT_NEAR(r, best_r, 1e-2);
    // At the closest interior point the error is normal to the path: s1 = 0.
    if (r > 0 && r < path.length()) {
      EXPECT_NEAR(path.errors(q, 0.0, r).s1, 0.0, 1e-6);
    }
  }
}

TEST(PlanarPath, RejectsDegenerateInput) {
  std::vector<Eigen::Vector2d> two = {{0, 0}, {1, 0}};
  EXPECT_THROW(PlanarPath{two}, InvalidArgument);
  std::vector<Eigen::Vector2d> dup = {{0, 0}, {0, 0}, {1, 0}};
  EXPECT_THROW(PlanarPath{dup}, InvalidArgument);
  std::vector<Eigen::Vector2d> nan = {{0, 0}, {kNaN, 0}, {1, 0}};
  EXPECT_THROW(PlanarPath{nan}, InvalidArgument);
}

TEST(PathFollowingLaw, ApproachAngleIsOddAndBounded) {
  const PathFollowingOptions o;
  for (double y : {0.1, 1.0, 10.0, 1e6}) {
    EXPECT_DOUBLE_EQ(approach_angle(-y, o), -approach_angle(y, o));
    EXPECT_LT(std::abs(approach_angle(y, o)), o.theta_a + 1e-15);
    EXPECT_LT(approach_angle(y, o), 0.0);  // left of the path → steer right
  }
}

TEST(PathFollowingLaw, StraightPathOnPathGivesZeroTurn) {
  const PathErrors e{};  // on the path, aligned, κ = 0
  const auto c = path_following_law(e, 2.0, {});
  EXPECT_DOUBLE_EQ(c.omega, 0.0);
  EXPECT_DOUBLE_EQ(c.s_dot, 2.0);
  // Curvature feed-forward (4.37): ω = κṡ when all errors are zero.
  const auto curved = path_following_law({.kappa = 0.05}, 2.0, {});
  EXPECT_NEAR(curved.omega, 0.1, 1e-12);
}

/// Integrates the Serret–Frenet model (4.33)–(4.35) on a straight path under the law.
double settle_lateral(double y0, double theta0) {
  const PathFollowingOptions o;
  double s1 = 0, y1 = y0, th = theta0;
  const double v = 3.0, dt = 1e-3;
  for (int k = 0; k < 20000; ++k) {
    const auto c = path_following_law({.s1 = s1, .y1 = y1, .theta = th}, v, o);
    s1 += dt * (v * std::cos(th) - c.s_dot);
    y1 += dt * (v * std::sin(th));
    th += dt * c.omega;
  }
  return std::abs(y1) + std::abs(th) + std::abs(s1);
}

TEST(PathFollowingLaw, ConvergesFromBothSides) {
  EXPECT_LT(settle_lateral(2.0, 0.0), 1e-4);
  EXPECT_LT(settle_lateral(-2.0, 0.0), 1e-4);
  EXPECT_LT(settle_lateral(0.5, 0.6), 1e-4);
  EXPECT_LT(settle_lateral(-0.5, -0.6), 1e-4);
}

TEST(PathFollowingLaw, PrintedEvenApproachAngleFailsFromOneSide) {
  // ERRATA (4.38): with δ = k3·y1² the blade cannot steer back from one side. Emulate it.
  const PathFollowingOptions o;
  auto run = [&](double y0) {
    double y1 = y0, th = 0;
    for (int k = 0; k < 20000; ++k) {
      const double delta = o.k3 * y1 * y1 * 0.1;
      const double dth = -o.k2 * (th - delta);
      th += 1e-3 * dth;
      y1 += 1e-3 * 3.0 * std::sin(th);
    }
    return std::abs(y1);
  };
  EXPECT_GT(std::max(run(1.0), run(-1.0)), 1.0);
}

TEST(HapticForces, DampingOpposesMotionAndIsBounded) {
  const HapticForceOptions o;
  const Eigen::Vector2d f = damping_force({0, 0}, {0.01, 0}, 1e-3, o);
  EXPECT_LT(f.x(), 0.0);
  EXPECT_NEAR(f.y(), 0.0, 1e-15);
  // 20 mm/s → (1 − e⁻¹) f_max.
  EXPECT_NEAR(damping_force({0, 0}, {0.02, 0}, 1e-3, o).norm(),
              (1 - std::exp(-1.0)) * o.damping_max_force, 1e-12);
  EXPECT_LE(damping_force({0, 0}, {1e9, 0}, 1e-3, o).norm(), o.damping_max_force + 1e-12);
  EXPECT_TRUE(damping_force({1, 1}, {1, 1}, 1e-3, o).isZero());
}

TEST(HapticForces, FixturePullsTowardsProxy) {
  const HapticForceOptions o{.kp = 0.5, .kd = 0.1};
  const Eigen::Vector2d f = fixture_force({1, 2}, {0, 0}, {0, 0}, {0, 0}, o);
  EXPECT_NEAR(f.x(), 0.5, 1e-15);
  EXPECT_NEAR(f.y(), 1.0, 1e-15);
  const Eigen::Vector2d g = fixture_force({0, 0}, {0, 0}, {0, 0}, {2, 0}, o);
  EXPECT_NEAR(g.x(), -0.2, 1e-15);  // opposes the relative velocity
}

TEST(TremorFilter, MatchesButterworthResponse) {
  TremorFilter<1> f({.cutoff_hz = 2.0, .sample_rate_hz = 1000.0});
  for (double hz : {0.2, 1.0, 2.0, 5.0, 10.0}) {
    // Bilinear transform: analog |H| at the pre-warped frequency.
    const double w = std::tan(kPi * hz / 1000.0) / std::tan(kPi * 2.0 / 1000.0);
    EXPECT_NEAR(f.gain(hz), 1.0 / std::sqrt(1.0 + std::pow(w, 8)), 1e-9) << hz;
  }
  EXPECT_LT(20 * std::log10(f.gain(8.0)), -45.0);  // physiological tremor band
  // Time-domain check: a 10 Hz sine of amplitude 1 comes out with amplitude |H(10)|.
  double peak = 0;
  for (int k = 0; k < 5000; ++k) {
    const double y = f.step(Eigen::Matrix<double, 1, 1>(std::sin(2 * kPi * 10 * k / 1000.0)))(0);
    if (k > 3000) peak = std::max(peak, std::abs(y));
  }
  EXPECT_NEAR(peak, f.gain(10.0), 1e-4);
  // Non-finite samples are ignored.
  const double before = f.output()(0);
  EXPECT_EQ(f.step(Eigen::Matrix<double, 1, 1>(kNaN))(0), before);
}

TEST(FeaturePredictor, TracksConstantVelocityBetweenFrames) {
  FeaturePredictor<2> p({.acceleration_noise = 1.0, .measurement_noise = 1e-6});
  const Eigen::Vector2d v(3.0, -1.0);
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 1e-3;
    if (k % 40 == 0) p.correct(v * t);
    if (k < 1000) p.predict(1e-3);
  }
  EXPECT_LT((p.position() - v * 1.0).norm(), 1e-4);
  EXPECT_LT((p.velocity() - v).norm(), 1e-2);
  // A prediction grows the covariance.
  const double before = p.filter().covariance().trace();
  p.predict(0.01);
  EXPECT_GT(p.filter().covariance().trace(), before);
  EXPECT_FALSE(p.correct({kNaN, 0}));
}

TEST(FeaturePredictor, StaleTrackHoldsInsteadOfDrifting) {
  FeaturePredictor<2> p({.max_horizon = 0.1});
  p.correct({0, 0});
  p.predict(0.04);
  p.correct({0.4, 0});  // 10 mm/s
  for (int k = 0; k < 2000; ++k) p.predict(1e-3);
  EXPECT_LT(p.position().norm(), 2.0);  // held after 0.1 s instead of drifting 20 mm
}

/// RMS of the 1 kHz blade estimate against the truth, for a blade moving along the Fig. 4.11 sine
/// at `speed` mm/s, seen at 25 frames/s with Gaussian noise σ (mm): Kalman prediction or hold.
double bridge_rms(bool predict, double speed, double sigma) {
  const PlanarPath path = make_sine_path();
  FeaturePredictor<2> p(HapticGuideOptions{}.predictor);  // the haptic loop's predictor
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, sigma);
  Eigen::Vector2d held = Eigen::Vector2d::Zero();
  double sum2 = 0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {  // 20 s at 1 kHz
    const Eigen::Vector2d truth = path.evaluate(2.0 + speed * k * 1e-3).position;
    if (k > 0) p.predict(1e-3);
    if (k % 40 == 0) {  // 25 frames/s
      const Eigen::Vector2d z = truth + Eigen::Vector2d(g(rng), g(rng));
      p.correct(z);
      held = z;
    }
    if (k >= 1000) {
      sum2 += ((predict ? Eigen::Vector2d(p.position()) : held) - truth).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(sum2 / n);
}

TEST(FeaturePredictor, KalmanBridgeBeatsHoldBetweenFrames) {
  // Without noise, hold lags by up to one frame: RMS = v·T/√3 (T = 40 ms), independent check.
  const double hold0 = bridge_rms(false, 3.0, 0.0);
  EXPECT_NEAR(hold0, 3.0 * 0.04 / std::sqrt(3.0), 0.05 * hold0);
  const double kalman0 = bridge_rms(true, 3.0, 0.0);
  // With the simulation's vision noise (0.01 mm).
  const double hold = bridge_rms(false, 3.0, 0.01), kalman = bridge_rms(true, 3.0, 0.01);
  std::printf(
      "25 Hz -> 1 kHz bridge at 3 mm/s: hold %.4f mm, Kalman %.4f mm RMS (x%.1f); "
      "noise-free hold %.4f, Kalman %.5f (x%.0f)\n",
      hold, kalman, hold / kalman, hold0, kalman0, hold0 / kalman0);
  EXPECT_GT(hold0 / kalman0, 10.0);
  EXPECT_GT(hold / kalman, 3.0);
}

TEST(CutSimulation, KalmanBridgeBeatsHoldInTheLoop) {
  // The same guided cut, the blade estimate between frames predicted or held (zero-order).
  CutSimulationOptions o{.duration = 15.0, .seed = 3, .sample_every = 1};
  const CutSimulationResult kalman = simulate_cut(o);
  o.guide.predict_between_frames = false;
  const CutSimulationResult hold = simulate_cut(o);
  auto force_rms = [](const CutSimulationResult& r) {
    double s2 = 0;
    for (const CutSample& c : r.samples) s2 += c.force * c.force;
    return std::sqrt(s2 / static_cast<double>(r.samples.size()));
  };
  std::printf(
      "guided cut: lateral RMS Kalman %.4f mm, hold %.4f mm (x%.2f); force RMS Kalman %.4f N, hold "
      "%.4f N (x%.2f)\n",
      kalman.lateral_rms, hold.lateral_rms, hold.lateral_rms / kalman.lateral_rms,
      force_rms(kalman), force_rms(hold), force_rms(hold) / force_rms(kalman));
  // Hold lags mostly along the tangent, which the lateral error barely sees: a modest gain in the
  // loop (×1.29 measured), the large one is in the bridge itself (test above).
  EXPECT_GT(hold.lateral_rms, 1.15 * kalman.lateral_rms);
  EXPECT_GT(force_rms(hold), force_rms(kalman));
}

HapticGuideOptions test_guide_options() { return {}; }

TEST(HapticGuide, StepAllocatesNothing) {
  const PlanarPath path = make_sine_path();
  HapticGuide guide(path, test_guide_options());
  guide.engage({1, 1}, 0.5, {0, 0});
  HapticInput in;
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 2000; ++k) {
    in.device_position = Eigen::Vector2d(0.003 * k, 0.0001 * k);
    in.has_vision = k % 40 == 0;
    in.vision_blade = Eigen::Vector2d(1 + 0.003 * k, 1);
    if (k == 500) in.device_position.x() = kNaN;
    (void)guide.step(in);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The counter does count: a vector allocation is seen.
  g_counting = true;
  {
    std::vector<double> v(10);
    v[0] = 1;
  }
  g_counting = false;
  EXPECT_GT(g_allocations.load(), 0);
}

TEST(HapticGuide, GarbageInputGivesFiniteBoundedOutput) {
  const PlanarPath path = make_sine_path();
  HapticGuideOptions o = test_guide_options();
  HapticGuide guide(path, o);
  EXPECT_EQ(guide.step({}).flags & kHapticNotEngaged, kHapticNotEngaged);
  guide.engage({1, 0.5}, 0.0, {0, 0});
  const double values[] = {kNaN, kInf, -kInf, 1e300, -1e300, 0.0, 1e-300};
  std::uint32_t seen = 0;
  for (int k = 0; k < 3000; ++k) {
    HapticInput in;
    in.device_position = Eigen::Vector2d(values[k % 7], values[(k / 7) % 7]);
    in.has_vision = k % 3 == 0;
    in.vision_blade = Eigen::Vector2d(values[(k / 3) % 7], values[(k / 5) % 7]);
    const HapticOutput out = guide.step(in);
    seen |= out.flags;
    ASSERT_TRUE(out.force.allFinite()) << k;
    ASSERT_LE(out.force.norm(), o.force.max_force + 1e-9);
    ASSERT_TRUE(std::isfinite(out.v) && out.v >= 0.0 && out.v <= o.max_speed);
    ASSERT_TRUE(std::isfinite(out.omega) && std::abs(out.omega) <= o.law.max_omega);
    ASSERT_TRUE(std::isfinite(out.blade_angle));
  }
  EXPECT_TRUE(seen & kHapticDeviceRejected);
  EXPECT_TRUE(seen & kHapticVisionRejected);
}

TEST(HapticGuide, StaleVisionStopsTheBlade) {
  const PlanarPath path = make_sine_path();
  HapticGuide guide(path);
  guide.engage({1, 0.0}, 0.0, {0, 0});
  HapticOutput out;
  for (int k = 0; k < 500; ++k) {  // moving stylus, no vision for 0.5 s
    HapticInput in;
    in.device_position = Eigen::Vector2d(0.005 * k, 0);
    out = guide.step(in);
  }
  EXPECT_TRUE(out.flags & kHapticVisionStale);
  EXPECT_EQ(out.v, 0.0);
  EXPECT_EQ(out.omega, 0.0);
}

TEST(CutSimulation, GuidedMeetsAccuracyGoalsAndBeatsManual) {
  const CutSimulationResult guided = simulate_cut({.mode = CutMode::kGuided});
  const CutSimulationResult manual = simulate_cut({.mode = CutMode::kManual});
  EXPECT_LE(guided.lateral_rms, 0.05);
  EXPECT_LE(guided.angle_rms_deg, 1.0);
  EXPECT_GT(manual.lateral_rms, 3 * guided.lateral_rms);
  EXPECT_GT(manual.angle_rms_deg, 2 * guided.angle_rms_deg);
  EXPECT_LE(guided.max_force, guided.samples.empty() ? 0.0 : 3.0 + 1e-9);
  EXPECT_GT(guided.completed_length, 40.0);
}

TEST(CutSimulation, GuidedConvergesFromBothSides) {
  for (double offset : {1.5, -1.5}) {
    const CutSimulationResult r =
        simulate_cut({.mode = CutMode::kGuided, .duration = 12.0, .start_offset = offset});
    EXPECT_LE(r.lateral_rms, 0.05) << offset;
    EXPECT_GT(std::abs(r.samples.front().lateral_error), 1.0);
  }
}

TEST(CutSimulation, PathFromMicroCameraImageKeepsTheGoals) {
  // The guide follows the path re-extracted from the rendered micro-camera image every vision
  // frame (25 Hz) instead of the true path; same operator, same seed.
  const CutSimulationResult truth = simulate_cut({.duration = 12.0, .seed = 2});
  const CutSimulationResult image =
      simulate_cut({.duration = 12.0, .path_from_image = true, .seed = 2});
  EXPECT_EQ(image.image_frames, 300u);  // 12 s at 25 frames/s
  EXPECT_LE(image.image_failures, 3u);
  // The extracted path lies within a pixel of the truth (RMS), a few px at worst.
  EXPECT_LT(image.path_deviation_rms_px, 1.0);
  EXPECT_GT(image.path_deviation_rms_px, 0.0);
  EXPECT_LT(image.path_deviation_max_px, 5.0);
  EXPECT_EQ(truth.image_frames, 0u);
  // The blade follows what the camera sees: the lateral error grows by about the path error
  // but stays within the goal (≤ 0.05 mm) and on the structure.
  EXPECT_GT(image.lateral_rms, truth.lateral_rms);
  EXPECT_LT(image.lateral_rms, truth.lateral_rms + 1.5 * image.path_deviation_rms_px * 0.025);
  EXPECT_LE(image.lateral_rms, 0.05);
  EXPECT_LE(image.angle_rms_deg, 1.0);
  EXPECT_EQ(image.time_on_structure, 1.0);
  std::printf(
      "cut path from image: lateral RMS %.4f mm vs %.4f mm from the truth, path deviation "
      "%.3f px RMS, %.3f px max\n",
      image.lateral_rms, truth.lateral_rms, image.path_deviation_rms_px,
      image.path_deviation_max_px);
}

TEST(CutSimulation, RejectsInvalidOptions) {
  EXPECT_THROW((void)simulate_cut({.duration = -1}), InvalidArgument);
  EXPECT_THROW((void)simulate_cut({.path_from_image = true, .image_width = 8}), InvalidArgument);
  EXPECT_THROW((void)simulate_cut({.path_from_image = true, .image_height = 64}),
               InvalidArgument);  // the 60 px structure does not fit
  CutSimulationOptions o;
  o.guide.law.theta_a = 2.0;
  EXPECT_THROW((void)simulate_cut(o), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::control

#include "onlinesurg/control/gaze_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {
namespace {
TEST(GazeSimulation, FilteredGazeAlignsTheCameraWithEachFixation) {
  const GazeSimulationResult r = simulate_gaze({});
  ASSERT_EQ(r.fixations.size(), 4u);
  EXPECT_EQ(r.status, GazeSimulationStatus::kConverged);
  // Jitter: the filter removes most of the 15 px tracker noise (the slow drift survives, so
  // less than the white-noise factor √((2 − k)/k) ≈ 11.5).
  EXPECT_NEAR(r.white_noise_reduction, 11.5, 0.1);
  EXPECT_GT(r.jitter_reduction, 3.5) << r.raw_jitter_px << " px raw, " << r.filtered_jitter_px;
  EXPECT_LT(r.jitter_reduction, r.white_noise_reduction);
  EXPECT_GT(r.raw_jitter_px, 19.0);  // √2 · √(15² + 4²) ≈ 22
  for (std::size_t i = 0; i < r.fixations.size(); ++i) {
    const FixationSummary& f = r.fixations[i];
    EXPECT_GT(f.initial_error_px, 100.0);  // every saccade moves the target far off-centre
    // Converged: the target ends within the settle radius, well inside the raw jitter.
    EXPECT_LT(f.final_error_px, 15.0);
    EXPECT_GE(f.settle_time, 0.0);
    // Saccade reaction within a bounded delay set by the filter: half-way after about τ ln 2
    // (0.21 s) plus the servo lag, never faster than the filter lets it (except the first
    // fixation: the filter starts with k = 1, a running mean, A.29).
    if (i > 0) {
      EXPECT_GT(f.reaction_time, 0.5 * 0.3 * std::log(2.0)) << i;
    }
    EXPECT_LT(f.reaction_time, 0.3 * std::log(2.0) + 0.25);
  }
  EXPECT_LT(r.max_rcm_distance, 1e-9);  // laparoscope kept on its trocar (mm)
  EXPECT_GT(r.invalid_samples, 0u);     // blinks happened ...
  EXPECT_EQ(r.held_steps, 0u);          // ... but shorter than max_gap: no hold
}

TEST(GazeSimulation, WithoutDriftJitterReductionIsTheWhiteNoiseFactor) {
  GazeSimulationOptions o;
  o.drift_px = 0;
  o.blink_interval = 0;
  o.fixation_duration = 8.0;
  const GazeSimulationResult r = simulate_gaze(o);
  EXPECT_NEAR(r.jitter_reduction, r.white_noise_reduction, 0.2 * r.white_noise_reduction);
}

TEST(GazeSimulation, LongerTimeScaleReactsSlowerButSmoothsMore) {
  GazeSimulationOptions follow, continuous;
  follow.filter.tau = 0.1;
  continuous.filter.tau = 0.8;
  continuous.fixation_duration = 8.0;
  const GazeSimulationResult a = simulate_gaze(follow), b = simulate_gaze(continuous);
  EXPECT_LT(a.max_reaction_time, b.max_reaction_time);
  EXPECT_LT(b.filtered_jitter_px, a.filtered_jitter_px);
  EXPECT_GT(b.fixations[1].reaction_time, 0.8 * std::log(2.0) * 0.5);
}

TEST(GazeSimulation, LostGazeHoldsTheCamera) {
  GazeSimulationOptions o;
  o.blink_interval = 2.0;
  o.blink_duration = 1.0;  // gaze lost for 1 s every 2 s, max_gap 0.3 s
  const GazeSimulationResult r = simulate_gaze(o);
  EXPECT_GT(r.held_steps, 100u);
  for (const GazeSample& s : r.samples) {
    EXPECT_TRUE(s.twist.allFinite());
    if (s.holding) {
      EXPECT_EQ(s.twist.norm(), 0.0);
    }
  }
}

TEST(GazeSimulation, RejectsInvalidOptions) {
  GazeSimulationOptions o;
  o.fixations.clear();
  EXPECT_THROW((void)simulate_gaze(o), InvalidArgument);
  o = {};
  o.tissue_distance = 10.0;  // in front of the laparoscope tip
  EXPECT_THROW((void)simulate_gaze(o), InvalidArgument);
  o = {};
  o.jitter_px = NAN;
  EXPECT_THROW((void)simulate_gaze(o), InvalidArgument);
  o = {};
  o.filter.tau = 0;
  EXPECT_THROW((void)simulate_gaze(o), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::control

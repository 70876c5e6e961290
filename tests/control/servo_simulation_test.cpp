#include "onlinesurg/control/servo_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {
namespace {
TEST(ServoSimulation, InstrumentConvergesBelowOnePixelWithin200Iterations) {
  const ServoSimulationResult r = simulate_servo({.task = ServoTask::kInstrument});
  EXPECT_EQ(r.status, ServoSimulationStatus::kConverged);
  ASSERT_GE(r.iterations_to_1px, 0);
  EXPECT_LT(r.iterations_to_1px, 200);
  EXPECT_LT(r.max_rcm_distance, 1e-6);    // 1e-9 m
  EXPECT_LT(r.max_twist_residual, 1e-9);  // every commanded twist is realisable through the trocar
  EXPECT_LT(r.final_error_3d, 0.05);
  // Error decays monotonically once image-based (up to numerical noise).
  for (std::size_t k = static_cast<std::size_t>(r.switch_iteration) + 1; k < r.samples.size();
       ++k) {
    EXPECT_LE(r.samples[k].error_px, r.samples[k - 1].error_px + 1e-6) << k;
  }
}

TEST(ServoSimulation, StartsPositionBasedOutsideTheViewAndSwitches) {
  ServoSimulationOptions o{.task = ServoTask::kInstrument, .iterations = 600};
  o.instrument_start = Eigen::Vector3d(60, 30, 70);  // outside the 640×480 view
  const ServoSimulationResult r = simulate_servo(o);
  ASSERT_GT(r.switch_iteration, 0);
  EXPECT_FALSE(r.samples.front().image_based);
  EXPECT_EQ(r.status, ServoSimulationStatus::kConverged);
  EXPECT_LT(r.final_error_3d, 0.05);  // the kinematic bias (≈3.5 mm) is removed by IBVS
}

TEST(ServoSimulation, CameraCentresTheInstrument) {
  const ServoSimulationResult r = simulate_servo({.task = ServoTask::kCamera});
  EXPECT_EQ(r.status, ServoSimulationStatus::kConverged);
  EXPECT_LT(r.final_error_px, 1.0);
  EXPECT_LT(r.max_rcm_distance, 1e-6);
  EXPECT_LT(r.max_twist_residual, 1e-9);
  EXPECT_GT(r.samples.front().error_px, 50.0);
}

TEST(ServoSimulation, RejectsInvalidOptions) {
  EXPECT_THROW((void)simulate_servo({.iterations = 0}), InvalidArgument);
  ServoSimulationOptions o;
  o.target.z() = -5;
  EXPECT_THROW((void)simulate_servo(o), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::control

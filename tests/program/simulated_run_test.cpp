#include "onlinesurg/program/simulated_run.hpp"

#include <gtest/gtest.h>

#include <string>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::program {
namespace {

TEST(SimulatedDissection, RunsToDoneAndItsJsonCarriesEveryStep) {
  const SimulatedDissectionRun run = run_simulated_dissection({}, nullptr);
  ASSERT_EQ(run.final_state, "done");
  const nlohmann::json j = to_json(run);
  EXPECT_EQ(j["state"], "done");
  ASSERT_EQ(j["steps"].size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(j["steps"][i]["number"], i + 1);
  EXPECT_EQ(j["steps"][1]["outcome"], "done");     // laparoscope following (follow_test.cpp)
  EXPECT_EQ(j["steps"][3]["outcome"], "skipped");  // no pattern given
  EXPECT_EQ(j["steps"][4]["outcome"], "done");
  ASSERT_EQ(j["transitions"].size(), run.log.size());
  EXPECT_EQ(j["transitions"][0]["event"], "start");
  EXPECT_EQ(j["transitions"].back()["to"], "done");
  EXPECT_DOUBLE_EQ(j["cut"]["rms_mm"].get<double>(), run.result.cut_rms_mm);
  EXPECT_LT(run.result.cut_rms_mm, 0.01);
  // The clock of the run is the program's: the last transition is at the simulated end.
  EXPECT_NEAR(run.log.back().time_s, run.simulated_seconds, 1e-3);
  // (The 20 s goal for the whole program is a benchmark's: bench/program, not a timed test.)
  EXPECT_GT(run.wall_seconds, 0.0);
  EXPECT_TRUE(j["commands_finite"].get<bool>());
  // Wall time per step: the cut's 1 kHz loop took some, and all steps fit in the run's wall time.
  double wall = 0.0;
  for (const StepReport& s : run.result.steps) wall += s.wall_s;
  EXPECT_GT(run.result.steps[4].wall_s, 0.0);
  EXPECT_LE(wall, run.wall_seconds);
  // Every cutting tick is timed (no pedal pause here: the haptic steps plus the tick that ends
  // the cut), and the percentiles are ordered.
  const TickTiming& t = run.cut_ticks;
  EXPECT_GE(t.ticks, run.result.cut_steps);
  EXPECT_LE(t.ticks, run.result.cut_steps + 2);
  EXPECT_GT(t.p50_us, 0.0);
  EXPECT_LE(t.p50_us, t.p99_us);
  EXPECT_LE(t.p99_us, t.p999_us);
  EXPECT_LE(t.p999_us, t.max_us);
  EXPECT_EQ(j["cut_ticks"]["ticks"].get<std::size_t>(), t.ticks);
}

TEST(SimulatedDissection, OrdinaryManipulationEndsRejected) {
  SimulatedDissectionOptions o;
  o.performed_gesture = "null";
  const SimulatedDissectionRun run = run_simulated_dissection(o, nullptr);
  EXPECT_EQ(run.final_state, "rejected");
  EXPECT_EQ(to_json(run)["steps"][0]["outcome"], "failed");
}

TEST(SimulatedDissection, InvalidOptionsAreRefused) {
  SimulatedDissectionOptions o;
  EXPECT_TRUE(o.is_valid(nullptr));
  o.max_seconds = 0.0;
  EXPECT_THROW((void)run_simulated_dissection(o, nullptr), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::program

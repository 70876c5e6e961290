#include "onlinesurg/core/timing.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace onlinesurg {
namespace {

TEST(Stopwatch, MeasuresAtLeastTheSleptTimeAndRestarts) {
  Stopwatch watch;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double first = watch.seconds();
  EXPECT_GE(first, 0.020);
  EXPECT_LT(first, 5.0);              // generous: a loaded machine, but not a stalled clock
  EXPECT_GE(watch.seconds(), first);  // steady clock: never goes back
  watch.restart();
  EXPECT_LT(watch.seconds(), first);
}

TEST(ReportProgress, ForwardsToTheCallbackAndIgnoresAnEmptyOne) {
  struct Call {
    std::size_t done, total;
    std::string stage;
  };
  std::vector<Call> calls;
  const ProgressCallback record = [&](std::size_t done, std::size_t total, std::string_view stage) {
    calls.push_back({done, total, std::string(stage)});
  };
  report_progress(record, 3, 10, "render");
  report_progress(record, 10, 10, "render");
  ASSERT_EQ(calls.size(), 2u);
  EXPECT_EQ(calls[0].done, 3u);
  EXPECT_EQ(calls[0].total, 10u);
  EXPECT_EQ(calls[1].stage, "render");
  EXPECT_NO_THROW(report_progress(ProgressCallback{}, 1, 2, "nothing"));
}

}  // namespace
}  // namespace onlinesurg

#include "onlinesurg/gesture/synthetic.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/io/json.hpp"

namespace onlinesurg::gesture {
namespace {
double path_length(const Trajectory& t, int hand) {
  double l = 0;
  for (std::size_t n = 1; n < t.size(); ++n) {
    l += (t.samples[n].instrument[static_cast<std::size_t>(hand)].position_mm -
          t.samples[n - 1].instrument[static_cast<std::size_t>(hand)].position_mm)
             .norm();
  }
  return l;
}

TEST(Synthetic, DeterministicForASeed) {
  const SyntheticUser u = random_user(7, "u");
  const Trajectory a = synthesize_demo(GestureKind::kSuture, u, 3);
  const Trajectory b = synthesize_demo(GestureKind::kSuture, u, 3);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t n = 0; n < a.size(); ++n) {
    EXPECT_EQ(a.samples[n].instrument[kRight].position_mm,
              b.samples[n].instrument[kRight].position_mm);
    EXPECT_EQ(a.samples[n].time_s, b.samples[n].time_s);
  }
  const Trajectory c = synthesize_demo(GestureKind::kSuture, u, 4);
  EXPECT_NE(a.samples.back().instrument[kRight].position_mm,
            c.samples.back().instrument[kRight].position_mm);
  EXPECT_NO_THROW(check_trajectory(a, "synthetic"));
}

TEST(Synthetic, GesturesFollowTheDescriptionOfTheStudy) {
  const SyntheticUser teacher = teacher_user(3);
  for (int r = 0; r < 5; ++r) {
    const Trajectory retract = synthesize_demo(GestureKind::kRetract, teacher, r);
    EXPECT_GT(path_length(retract, kRight), 40.0);  // one long movement of the right hand
    // The resting hand only trembles: far less travel than the moving one.
    EXPECT_LT(path_length(retract, kLeft), 0.5 * path_length(retract, kRight));
    const Trajectory knot = synthesize_demo(GestureKind::kKnotTying, teacher, r);
    const double ratio = path_length(knot, kLeft) / path_length(knot, kRight);
    EXPECT_NEAR(ratio, 1.0, 0.25);  // symmetric, both hands
    const Trajectory measure = synthesize_demo(GestureKind::kMeasureDistance, teacher, r);
    auto distance = [&](std::size_t n) {
      return (measure.samples[n].instrument[kLeft].position_mm -
              measure.samples[n].instrument[kRight].position_mm)
          .norm();
    };
    double closest = 1e9;
    for (std::size_t n = 0; n < measure.size(); ++n) closest = std::min(closest, distance(n));
    EXPECT_LT(closest, 0.6 * distance(0));  // toward the other hand
    EXPECT_NEAR(distance(measure.size() - 1), distance(0), 0.25 * distance(0));  // and back
  }
  SyntheticUser lefty = teacher;
  lefty.left_handed = true;
  const Trajectory retract = synthesize_demo(GestureKind::kRetract, lefty, 0);
  EXPECT_GT(path_length(retract, kLeft), 2.0 * path_length(retract, kRight));
}

TEST(Synthetic, SetsBeyondTheDemonstrationLimitAreRefused) {
  const std::vector<SyntheticUser> users(1000, teacher_user(1));
  EXPECT_THROW((void)synthesize_set(users, 100, true), InvalidArgument);  // 500,000 demos
}

}  // namespace
}  // namespace onlinesurg::gesture

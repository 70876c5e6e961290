#include "onlinesurg/tracking/evaluation.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/tracking/synthetic.hpp"

namespace onlinesurg::tracking {
namespace {
TEST(Evaluation, SequenceFolderRoundTrip) {
  SyntheticOptions options;
  options.frames = 3;
  const SyntheticSequence seq(options);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "onlinesurg_tracking_roundtrip";
  std::filesystem::remove_all(dir);
  write_sequence(dir, seq);
  EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "000002.png"));
  const auto kin = read_kinematics_csv(dir / "kinematics.csv");
  ASSERT_EQ(kin.size(), 3u);
  EXPECT_NEAR((kin[1].k3 - seq.prediction(1).k3).norm(), 0.0, 1e-9);
  EXPECT_NEAR((kin[2].position_mm - seq.prediction(2).position_mm).norm(), 0.0, 1e-9);
  const auto truth = read_endovis_csv(dir / "ground_truth.csv");
  ASSERT_EQ(truth.size(), 3u);
  EXPECT_NEAR((truth[0].shaft_end - seq.truth(0).state.end()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(truth[0].rotation, seq.truth(0).state.theta, 1e-12);
  std::filesystem::remove_all(dir);
}

TEST(Evaluation, EndoVisReaderRejectsMalformedFiles) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "onlinesurg_tracking_endovis";
  std::filesystem::create_directories(dir);
  {
    std::FILE* f = std::fopen((dir / "good.csv").c_str(), "w");
    std::fputs("x,y,rot,hx,hy,clasper\n100,200,0.5,110,210,0.2\nnan,nan,nan,nan,nan,nan\n", f);
    std::fclose(f);
    f = std::fopen((dir / "bad.csv").c_str(), "w");
    std::fputs("100,200,0.5,110,210\n", f);
    std::fclose(f);
  }
  const auto frames = read_endovis_csv(dir / "good.csv");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(frames[0].visible());
  EXPECT_FALSE(frames[1].visible());
  EXPECT_DOUBLE_EQ(frames[0].head.y(), 210.0);
  EXPECT_THROW((void)read_endovis_csv(dir / "bad.csv"), InputError);
  EXPECT_THROW((void)read_endovis_csv(dir / "missing.csv"), InputError);
  std::filesystem::remove_all(dir);
}

TEST(Evaluation, ErrorStatsOfKnownSet) {
  const ErrorStats s = error_stats({1, 2, 3, 4, std::nan(""), 100});
  EXPECT_EQ(s.count, 5);
  EXPECT_DOUBLE_EQ(s.mean, 22.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  EXPECT_NEAR(s.p95, 4.0 + 0.8 * 96.0, 1e-12);
  EXPECT_EQ(error_stats({}).count, 0);
}

}  // namespace
}  // namespace onlinesurg::tracking

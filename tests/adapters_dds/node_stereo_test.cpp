// The stereo laparoscope and `node stereo`: the rig's right eye is the left one shifted by the
// baseline (the tip's truth in both cameras: the same point, the same row, the column shifted by
// f·b/z, (2.10)); the CLI names its topics and exits 2 on bad options; and (multi-process, CTest
// entry adapters_dds.stereo_process, label multi_process) `node robot --laparoscope --stereo` and
// `node stereo` as two processes: disparities and point clouds of the rendered pairs arrive here,
// their depths those of the rendered scene (the tissue 130 mm away, the instrument in front).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "adapters_dds/child_process.hpp"
#include "adapters_dds/dds_test_env.hpp"
#include "adapters_dds/guide_checks.hpp"
#include "adapters_dds/stereo_outputs.hpp"
#include "onlinesurg/adapters/dds/laparoscope.hpp"
#include "onlinesurg/adapters/dds/transport.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace std::chrono_literals;
using namespace testing;  // dds_test_env.hpp, child_process.hpp, guide_checks.hpp,
                          // stereo_outputs.hpp

TEST(LaparoscopeRigStereo, RightEyeIsTheLeftShiftedByTheBaseline) {
  LaparoscopeRigOptions o;
  o.render.threads = 2;
  o.stereo_baseline_mm = 5.0;
  const LaparoscopeRig rig(o);
  const camera::StereoRig stereo = rig.stereo_rig();
  std::string why;
  ASSERT_TRUE(stereo.is_valid(&why)) << why;
  EXPECT_NEAR(stereo.baseline(), 5.0, 1e-12);
  EXPECT_TRUE(stereo.T_right_left.translation().isApprox(Eigen::Vector3d(-5.0, 0.0, 0.0)));
  const sim::LaparoscopeFrame left = rig.render(o.arm_home, o.camera_home, 0.0);
  const sim::LaparoscopeFrame right = rig.render_right(o.arm_home, o.camera_home, 0.0);
  ASSERT_EQ(right.image.size(), left.image.size());
  // The same tip, seen from 5 mm to the right: x smaller by b, y and z the same.
  EXPECT_TRUE(
      (right.truth.tip_mm - (left.truth.tip_mm - Eigen::Vector3d(5.0, 0.0, 0.0))).isZero(1e-6));
  const double f = rig.lens().intrinsics().fx;
  const double z = left.truth.tip_mm.z();
  EXPECT_NEAR(right.truth.tip_ideal_px.y(), left.truth.tip_ideal_px.y(), 1e-6);
  EXPECT_NEAR(left.truth.tip_ideal_px.x() - right.truth.tip_ideal_px.x(), f * 5.0 / z, 1e-6);
  EXPECT_GT(cv::norm(left.image, right.image, cv::NORM_L1), 0.0);  // another view
  LaparoscopeRigOptions bad = o;
  bad.stereo_baseline_mm = 0.0;
  EXPECT_FALSE(bad.is_valid(nullptr));
  LaparoscopeServerOptions server;
  server.right_image_topic = server.image_topic;
  EXPECT_FALSE(server.is_valid(&why));
  server.right_image_topic = "right";
  EXPECT_FALSE(server.is_valid(nullptr));
  server.right_image_topic = "/ECM/right/image_raw";
  EXPECT_TRUE(server.is_valid(&why)) << why;
}

bool cli_built() { return !cli_path().empty() && ::access(cli_path().c_str(), X_OK) == 0; }

TEST(NodeStereoCli, NamesItsTopicsAndBadOptionsExitTwo) {
  if (!cli_built()) GTEST_SKIP() << "onlinesurg CLI not built: " << cli_path();
  const std::filesystem::path dir = onlinesurg::testing::make_temp_dir();
  const std::string out = (dir / "stereo.json").string();
  const std::string ns = "onlinesurg_cli_" + std::to_string(::getpid());
  // Nothing publishes: 0.3 s, exit 0, nothing matched, the topics derived from the namespace.
  ASSERT_EQ(
      run_node("stereo", {"--laparoscope", ns + "/ECM", "--duration-s", "0.3", "--json"}, out), 0);
  const nlohmann::json s = read_json(out);
  EXPECT_EQ(s["left_topic"], "/" + ns + "/ECM/left/image_raw");
  EXPECT_EQ(s["right_topic"], "/" + ns + "/ECM/right/image_raw");
  EXPECT_EQ(s["disparity_topic"], "/" + ns + "/ECM/disparity");
  EXPECT_EQ(s["points_topic"], "/" + ns + "/ECM/points");
  EXPECT_EQ(s["calibration"], "laparoscope");
  EXPECT_EQ(s["undistort"], true);  // the simulated laparoscope's frames are distorted
  EXPECT_EQ(s["pairs_matched"], 0);
  EXPECT_EQ(s["disparities_published"], 0);
  EXPECT_EQ(s["stopped_by"], "duration");
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--points-topic", "no_slash"},
        {"--laparoscope", "ECM 1"},
        {"--max-pair-skew-ms", "-1"},
        {"--duration-s", "-1"},
        {"--max-disparity", "1"},
        {"--calib", (dir / "missing.yaml").string()}}) {
    EXPECT_EQ(run_node("stereo", bad), 2) << bad[0] << " " << bad[1];
  }
  // The right eye belongs to a laparoscope.
  EXPECT_EQ(run_node("robot", {"--stereo", "--duration-s", "0.1"}), 2);
}

TEST(NodeStereoTest, RobotStereoLaparoscopeAndStereoNodeAsTwoProcesses) {
  if (const auto why = multi_process_skip("adapters_dds.stereo_process")) GTEST_SKIP() << *why;
  const Participant participant(((void)ensure_loopback_config(), test_domain()));
  const std::string ns = "onlinesurg_stereo_" + std::to_string(::getpid());
  const std::string ecm = ns + "/ECM";
  StereoOutputs got;
  // Reliable readers (the node writes reliably): the 5 MB cloud crosses UDP in fragments, and a
  // best-effort reader loses the sample with any one of them.
  EndpointOptions reliable;
  reliable.qos = QosProfile::kDefault;
  const StereoOutputReaders readers(participant, "/" + ecm + "/disparity", "/" + ecm + "/points",
                                    got, reliable);
  const std::filesystem::path dir = onlinesurg::testing::make_temp_dir();
  const std::string robot_out = (dir / "robot.json").string();
  const std::string stereo_out = (dir / "stereo.json").string();
  const std::string domain = std::to_string(test_domain());
  // Pairs at 1 Hz: two PAL renders on one thread take several hundred ms, a PAL pair's matching
  // about as long.
  Child robot(
      {cli_path(), "-q", "node", "robot", "--arm", ns + "/PSM1", "--laparoscope", ecm, "--stereo",
       "--camera-rate-hz", "1", "--domain", domain, "--duration-s", "600", "--json"},
      robot_out);
  ASSERT_GT(robot.pid(), 0);
  Child stereo({cli_path(), "-q", "node", "stereo", "--laparoscope", ecm, "--domain", domain,
                "--duration-s", "600", "--json"},
               stereo_out);
  ASSERT_GT(stereo.pid(), 0);
  ASSERT_TRUE(
      wait_until([&] { return got.disparity_count() >= 2 && got.cloud_count() >= 2; }, 180s))
      << "fewer than two disparities and clouds arrived";
  stereo.signal(SIGTERM);
  ASSERT_EQ(stereo.exit_code(60s), 0) << "stereo did not exit cleanly";
  robot.signal(SIGTERM);
  ASSERT_EQ(robot.exit_code(60s), 0) << "robot did not exit cleanly";
  const nlohmann::json s = read_json(stereo_out);
  const nlohmann::json r = read_json(robot_out);
  std::printf(
      "two processes: robot %llu left + %llu right frames (%.0f ms per pair rendered); stereo "
      "%llu pairs formed, %llu matched (%.0f ms each), %llu unpaired, last valid fraction %.2f\n",
      r["laparoscope"]["frames_published"].get<unsigned long long>(),
      r["laparoscope"]["right_frames_published"].get<unsigned long long>(),
      r["laparoscope"]["render_ms_mean"].get<double>(), s["pairs_formed"].get<unsigned long long>(),
      s["pairs_matched"].get<unsigned long long>(), s["mean_match_ms"].get<double>(),
      s["frames_unpaired"].get<unsigned long long>(), s["last_valid_fraction"].get<double>());
  EXPECT_GE(s["pairs_matched"].get<std::uint64_t>(), 2u);
  EXPECT_EQ(s["frames_wrong_size"], 0);
  EXPECT_EQ(s["pairs_encoding_mismatch"], 0);
  EXPECT_EQ(s["transport_refused"], 0);
  // Left and right of one render share a stamp: every frame pairs but at the run's edges.
  EXPECT_LE(s["frames_unpaired"].get<std::uint64_t>(), 2u);
  const std::scoped_lock lock(got.mutex);
  ASSERT_GE(got.clouds.size(), 2u);
  // Every pair the node matched arrived whole, as the node published it.
  EXPECT_EQ(s["clouds_published"].get<std::uint64_t>(), got.clouds.size());
  EXPECT_EQ(s["disparities_published"].get<std::uint64_t>(), got.disparities.size());
  const FloatImage& d = got.disparities.front();
  EXPECT_EQ(d.image.size(), cv::Size(720, 576));
  const auto xyz = xyz_points(got.clouds.front());
  ASSERT_TRUE(xyz.has_value());
  ASSERT_EQ(xyz->size(), d.image.size());
  // The depths of the scene: the tissue's mean depth is 130 mm, the instrument in front of it.
  std::vector<float> z;
  for (int v = 0; v < xyz->rows; ++v)
    for (int u = 0; u < xyz->cols; ++u)
      if (const float zi = xyz->at<cv::Vec3f>(v, u)[2]; std::isfinite(zi)) z.push_back(zi);
  ASSERT_GT(z.size(), xyz->total() / 2) << "fewer than half the pixels have a depth";
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  const double median_m = z[z.size() / 2];
  std::printf("median depth %.1f mm over %zu valid pixels\n", 1e3 * median_m, z.size());
  EXPECT_GT(median_m, 0.08);
  EXPECT_LT(median_m, 0.18);
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

#pragma once
// One harness per device implementation for the typed safety-contract test: how to read the
// device's main stream, how to make it stop answering, and (for devices with commands) a valid,
// a NaN and a malformed command plus the state a command changes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "onlinesurg/adapters.hpp"
#include "onlinesurg/robot/arm.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/rig.hpp"
#include "onlinesurg/testing/temp_dir.hpp"
#ifdef ONLINESURG_TEST_VIDEO
#include <opencv2/videoio.hpp>

#include "onlinesurg/adapters/video_stereo_camera.hpp"
#endif

namespace onlinesurg::adapters::test {

using namespace std::chrono_literals;

/// A kinematics CSV for the six-axis arm: `rows` records 10 ms apart.
inline std::filesystem::path write_six_axis_csv(const std::filesystem::path& dir, int rows) {
  const std::filesystem::path path = dir / "kinematics.csv";
  std::ofstream out(path);
  out << "time_s,q1,q2,q3,q4,q5,q6\n";
  for (int r = 0; r < rows; ++r) {
    out << 0.01 * r;
    for (int j = 0; j < 6; ++j) out << "," << 0.1 * (j + 1) + 0.01 * r;
    out << "\n";
  }
  return path;
}

/// A folder of `count` pairs name_left.png / name_right.png, 8×6 grey, values 10·i and 10·i+5.
inline std::filesystem::path write_pair_folder(const std::filesystem::path& dir, int count) {
  const std::filesystem::path folder = dir / "pairs";
  std::filesystem::create_directories(folder);
  for (int i = 0; i < count; ++i) {
    const std::string name = "p" + std::to_string(i);
    cv::imwrite((folder / (name + "_left.png")).string(),
                cv::Mat(6, 8, CV_8UC1, cv::Scalar(10 * i)));
    cv::imwrite((folder / (name + "_right.png")).string(),
                cv::Mat(6, 8, CV_8UC1, cv::Scalar(10 * i + 5)));
  }
  return folder;
}

struct HarnessBase {
  std::shared_ptr<ManualClock> clock = std::make_shared<ManualClock>();
  SafetyOptions safety{};
};

/// Arm harnesses: servo_jp is the command under test.
template <typename Arm>
struct ArmHarness : HarnessBase {
  std::unique_ptr<Arm> arm;
  ReadStatus read() { return arm->measured_js().status; }
  CommandStatus valid(TimePoint stamp) {
    return arm->servo_jp({arm->setpoint_js().value.position.array() + 0.05, stamp});
  }
  CommandStatus nan(TimePoint stamp) {
    Eigen::VectorXd q = arm->setpoint_js().value.position;
    q(0) = std::numeric_limits<double>::quiet_NaN();
    return arm->servo_jp({q, stamp});
  }
  CommandStatus malformed(TimePoint stamp) {  // one joint too many
    return arm->servo_jp({Eigen::VectorXd::Zero(arm->dof() + 1), stamp});
  }
  Eigen::VectorXd effect() { return arm->setpoint_js().value.position; }
  CommandCounters counters() { return arm->command_counters(); }
};

struct SimulatedArmHarness : ArmHarness<SimulatedArm> {
  static constexpr CommandStatus kValidStatus = CommandStatus::kAccepted;
  static constexpr const char* kName = "SimulatedArm";
  SimulatedArmHarness() {
    arm = std::make_unique<SimulatedArm>(robot::six_axis_arm(),
                                         SimulatedArmOptions{.safety = safety}, clock);
  }
  void stop() { arm->set_responding(false); }
};

struct CsvReplayArmHarness : ArmHarness<ReplayArm> {
  static constexpr CommandStatus kValidStatus = CommandStatus::kUnsupported;
  static constexpr const char* kName = "ReplayArmCsv";
  std::filesystem::path dir = testing::make_temp_dir();
  CsvReplayArmHarness() {
    arm = std::make_unique<ReplayArm>(
        read_kinematics_csv(write_six_axis_csv(dir, 20), robot::six_axis_arm()),
        ReplayArmOptions{.safety = safety}, clock);
  }
  ~CsvReplayArmHarness() { std::filesystem::remove_all(dir); }
  void stop() { clock->advance(std::chrono::duration_cast<Duration>(0.19s)); }  // the last record
};

struct SimulatedHapticHarness : HarnessBase {
  static constexpr CommandStatus kValidStatus = CommandStatus::kAccepted;
  static constexpr const char* kName = "SimulatedHapticDevice";
  std::unique_ptr<SimulatedHapticDevice> device;
  SimulatedHapticHarness() {
    SimulatedHapticOptions o{.safety = safety};
    o.cut.duration = 1.0;
    device = std::make_unique<SimulatedHapticDevice>(o, clock);
  }
  ReadStatus read() { return device->measured_cp().status; }
  void stop() { device->set_responding(false); }
  CommandStatus valid(TimePoint stamp) {
    return device->servo_cf({(Vector6d() << 0.5, -0.2, 0, 0, 0, 0).finished(), stamp});
  }
  CommandStatus nan(TimePoint stamp) {
    return device->servo_cf(
        {(Vector6d() << std::numeric_limits<double>::quiet_NaN(), 0, 0, 0, 0, 0).finished(),
         stamp});
  }
  CommandStatus malformed(TimePoint stamp) {  // beyond max_force_n (unbounded)
    return device->servo_cf({(Vector6d() << 1e6, 0, 0, 0, 0, 0).finished(), stamp});
  }
  Eigen::VectorXd effect() { return device->rendered_wrench(); }
  CommandCounters counters() { return device->command_counters(); }
};

/// Sensor harnesses (no commands).
struct SimulatedCameraHarness : HarnessBase {
  static constexpr const char* kName = "SimulatedStereoCamera";
  std::unique_ptr<SimulatedStereoCamera> camera;
  SimulatedCameraHarness() {
    auto scene = std::make_shared<sim::Scene>(sim::make_scene({}));
    auto renderer = std::make_shared<sim::StereoRenderer>(
        sim::naneye_stereo_rig(), sim::RenderOptions{.samples_per_pixel = 1, .threads = 1});
    camera = std::make_unique<SimulatedStereoCamera>(
        scene, renderer, nullptr, SimulatedCameraOptions{.safety = safety}, clock);
  }
  ReadStatus read() { return camera->read().status; }
  void stop() { camera->set_responding(false); }
};

struct ImageFolderHarness : HarnessBase {
  static constexpr const char* kName = "ImageFolderStereoCamera";
  std::filesystem::path dir = testing::make_temp_dir();
  std::unique_ptr<ImageFolderStereoCamera> camera;
  ImageFolderHarness() {
    camera = std::make_unique<ImageFolderStereoCamera>(write_pair_folder(dir, 3),
                                                       ImageFolderOptions{.safety = safety}, clock);
  }
  ~ImageFolderHarness() { std::filesystem::remove_all(dir); }
  ReadStatus read() { return camera->read().status; }
  void stop() {
    for (int i = 0; i < 3; ++i) static_cast<void>(camera->read());  // to the end of the folder
  }
};

struct SimulatedEyeTrackerHarness : HarnessBase {
  static constexpr const char* kName = "SimulatedEyeTracker";
  std::unique_ptr<SimulatedEyeTracker> tracker;
  SimulatedEyeTrackerHarness() {
    SimulatedEyeTrackerOptions o{.safety = safety};
    o.gaze.fixations = {{5.0, 5.0}};
    o.gaze.fixation_duration = 1.0;
    tracker = std::make_unique<SimulatedEyeTracker>(o, clock);
  }
  ReadStatus read() { return tracker->read().status; }
  void stop() { tracker->set_responding(false); }
};

#ifdef ONLINESURG_TEST_VIDEO
/// A side-by-side MJPG AVI of `frames` frames, 2·width × height, frame i filled with 20·i (left)
/// and 20·i + 10 (right) plus a horizontal ramp.
inline std::filesystem::path write_side_by_side_avi(const std::filesystem::path& dir, int frames,
                                                    int width, int height, double fps) {
  const std::filesystem::path path = dir / "stereo.avi";
  cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                         cv::Size(2 * width, height), true);
  if (!writer.isOpened()) return {};
  for (int i = 0; i < frames; ++i) {
    cv::Mat frame(height, 2 * width, CV_8UC3);
    for (int c = 0; c < 2 * width; ++c) {
      const int base = c < width ? 20 * i : 20 * i + 10;
      frame.col(c).setTo(cv::Scalar::all(base + (c % width) / 4));
    }
    writer.write(frame);
  }
  return path;
}

struct VideoCameraHarness : HarnessBase {
  static constexpr const char* kName = "VideoStereoCamera";
  std::filesystem::path dir = testing::make_temp_dir();
  std::unique_ptr<VideoStereoCamera> camera;
  VideoCameraHarness() {
    const auto path = write_side_by_side_avi(dir, 3, 32, 16, 25.0);
    camera = std::make_unique<VideoStereoCamera>(
        VideoStereoOptions{.sources = {path.string()}, .safety = safety}, clock);
  }
  ~VideoCameraHarness() {
    camera.reset();
    std::filesystem::remove_all(dir);
  }
  ReadStatus read() { return camera->read().status; }
  void stop() {
    for (int i = 0; i < 3; ++i) static_cast<void>(camera->read());  // to the end of the file
  }
};
#endif

}  // namespace onlinesurg::adapters::test

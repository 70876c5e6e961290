#include "onlinesurg/tracking/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/image.hpp"

namespace onlinesurg::tracking {
namespace fs = std::filesystem;

std::vector<EndoVisFrame> read_endovis_csv(const fs::path& path) {
  const io::CsvTable table =
      io::read_csv(path, {.expected_columns = 6, .allow_header = true, .allow_non_finite = true});
  std::vector<EndoVisFrame> out;
  out.reserve(table.rows.size());
  for (const auto& r : table.rows) {
    EndoVisFrame f;
    f.shaft_end = {r[0], r[1]};
    f.rotation = r[2];
    f.head = {r[3], r[4]};
    f.clasper = r[5];
    out.push_back(f);
  }
  return out;
}

void write_endovis_csv(const fs::path& path, const std::vector<EndoVisFrame>& frames) {
  io::CsvTable table;
  table.header = {"shaft_end_x", "shaft_end_y", "rotation", "head_x", "head_y", "clasper"};
  for (const auto& f : frames) {
    table.rows.push_back(
        {f.shaft_end.x(), f.shaft_end.y(), f.rotation, f.head.x(), f.head.y(), f.clasper});
  }
  io::write_csv(path, table);
}

const std::vector<std::string>& kinematics_header() {
  static const std::vector<std::string> header = {"time_s", "k1_x", "k1_y", "k2_x",
                                                  "k2_y",   "k3_x", "k3_y", "tip_x",
                                                  "tip_y",  "x_mm", "y_mm", "z_mm"};
  return header;
}

std::vector<KinematicPrediction> read_kinematics_csv(const fs::path& path) {
  const io::CsvTable table =
      io::read_csv(path, {.expected_columns = 12, .allow_header = true, .allow_non_finite = true});
  std::vector<KinematicPrediction> out;
  out.reserve(table.rows.size());
  for (const auto& r : table.rows) {
    KinematicPrediction p;
    p.time_s = r[0];
    p.k1 = {r[1], r[2]};
    p.k2 = {r[3], r[4]};
    p.k3 = {r[5], r[6]};
    p.tip = {r[7], r[8]};
    p.position_mm = {r[9], r[10], r[11]};
    out.push_back(p);
  }
  return out;
}

void write_kinematics_csv(const fs::path& path, const std::vector<KinematicPrediction>& rows) {
  io::CsvTable table;
  table.header = kinematics_header();
  for (const auto& p : rows) {
    table.rows.push_back({p.time_s, p.k1.x(), p.k1.y(), p.k2.x(), p.k2.y(), p.k3.x(), p.k3.y(),
                          p.tip.x(), p.tip.y(), p.position_mm.x(), p.position_mm.y(),
                          p.position_mm.z()});
  }
  io::write_csv(path, table);
}

void write_sequence(const fs::path& folder, const SyntheticSequence& sequence,
                    const ProgressCallback& progress) {
  fs::create_directories(folder / "frames");
  std::vector<KinematicPrediction> kinematics;
  std::vector<EndoVisFrame> truth;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = static_cast<std::size_t>(sequence.size());
  for (int i = 0; i < sequence.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    io::write_image(folder / "frames" / name, sequence.render(i));
    kinematics.push_back(sequence.prediction(i));
    const SyntheticTruth& t = sequence.truth(i);
    EndoVisFrame f;
    if (t.visible) {
      f.shaft_end = t.state.end();
      f.rotation = t.state.theta;
      f.head = t.tip;
      f.clasper = t.clasper_rad;
    } else {
      f.shaft_end = {nan, nan};
      f.rotation = nan;
      f.head = {nan, nan};
      f.clasper = nan;
    }
    truth.push_back(f);
    report_progress(progress, static_cast<std::size_t>(i) + 1, n, "rendering");
  }
  write_kinematics_csv(folder / "kinematics.csv", kinematics);
  write_endovis_csv(folder / "ground_truth.csv", truth);
  if (sequence.joint_space()) {
    std::vector<JointReadings> joints;
    for (int i = 0; i < sequence.size(); ++i) joints.push_back(sequence.joints(i));
    write_joint_csv(folder / "joints.csv", joints);
    write_robot_description(folder / "robot.json", sequence.calibrated_robot());
    write_robot_description(folder / "robot_true.json", sequence.true_robot());
  }
}

ErrorStats error_stats(std::vector<double> errors) {
  std::erase_if(errors, [](double e) { return !std::isfinite(e); });
  ErrorStats s;
  s.count = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  double sum = 0.0;
  for (const double e : errors) sum += e;
  s.mean = sum / static_cast<double>(errors.size());
  auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(errors.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(errors.size() - 1, lo + 1);
    return errors[lo] + (pos - static_cast<double>(lo)) * (errors[hi] - errors[lo]);
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  s.max = errors.back();
  return s;
}

namespace {
void draw_model(cv::Mat& image, const ShaftState& s, const cv::Scalar& colour, int thickness) {
  if (!s.finite()) return;
  const Eigen::Vector2d a = s.axis(), n = s.side(), t = s.end();
  const double len = std::min(s.hy, 160.0);
  const Eigen::Vector2d corners[4] = {t + s.hx * n, t + len * a + s.hx * n, t + len * a - s.hx * n,
                                      t - s.hx * n};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& p = corners[k];
    const Eigen::Vector2d& q = corners[(k + 1) % 4];
    cv::line(image, cv::Point2d(p.x(), p.y()), cv::Point2d(q.x(), q.y()), colour, thickness,
             cv::LINE_AA);
  }
}
}  // namespace

cv::Mat draw_overlay(const cv::Mat& frame, const FrameResult& result) {
  check_argument(frame.type() == CV_8UC3, "draw_overlay: frame must be CV_8UC3");
  cv::Mat out = frame.clone();
  const cv::Scalar blue(255, 80, 0), yellow(0, 230, 255), grey(160, 160, 160);
  draw_model(out, result.predicted, blue, 1);
  if (result.predicted_tip.allFinite()) {
    cv::circle(out, cv::Point2d(result.predicted_tip.x(), result.predicted_tip.y()), 5, blue, 1,
               cv::LINE_AA);
  }
  const cv::Scalar tracked = result.good() ? yellow : grey;
  draw_model(out, result.state, tracked, 2);
  if (result.tip.allFinite())
    cv::circle(out, cv::Point2d(result.tip.x(), result.tip.y()), 5, tracked, 2, cv::LINE_AA);
  cv::putText(out, to_string(result.status), cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7,
              tracked, 2, cv::LINE_AA);
  return out;
}

}  // namespace onlinesurg::tracking

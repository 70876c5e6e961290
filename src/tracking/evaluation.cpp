#include "onlinesurg/tracking/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>
#include "onlinesurg/camera/calibration_io.hpp"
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

void write_sequence(const fs::path& folder, const SequenceFiles& files,
                    const ProgressCallback& progress) {
  const std::size_t n = files.kinematics.size();
  check_argument(files.truth.empty() || files.truth.size() == n,
                 "write_sequence: ", files.truth.size(), " ground-truth rows for ", n, " frames");
  check_argument(static_cast<bool>(files.frame), "write_sequence: no frame source");
  fs::create_directories(folder / "frames");
  for (std::size_t i = 0; i < n; ++i) {
    io::write_image(folder / "frames" / sequence_frame_name(i), files.frame(i));
    report_progress(progress, i + 1, n, "rendering");
  }
  write_kinematics_csv(folder / "kinematics.csv", files.kinematics);
  if (!files.truth.empty()) write_endovis_csv(folder / "ground_truth.csv", files.truth);
  if (files.camera) camera::write_camera(folder / kSequenceCameraFile, *files.camera);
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

PooledErrorStats pool_error_stats(const std::vector<ErrorStats>& stats) {
  PooledErrorStats p;
  double sum = 0.0;
  for (std::size_t i = 0; i < stats.size(); ++i) {
    const ErrorStats& s = stats[i];
    check_argument(s.count >= 0, "pool_error_stats: entry ", i, " has count ", s.count);
    if (s.count == 0) continue;
    check_argument(std::isfinite(s.mean) && std::isfinite(s.max), "pool_error_stats: entry ", i,
                   " has mean ", s.mean, ", max ", s.max);
    sum += s.mean * s.count;
    p.max = p.count == 0 ? s.max : std::max(p.max, s.max);
    p.count += s.count;
  }
  if (p.count > 0) p.mean = sum / static_cast<double>(p.count);
  return p;
}

nlohmann::json to_json(const PooledErrorStats& s) {
  return {{"frames", s.count}, {"mean_px", s.mean}, {"max_px", s.max}};
}

nlohmann::json to_json(const ErrorStats& s) {
  return {{"frames", s.count},
          {"mean_px", s.mean},
          {"median_px", s.median},
          {"p95_px", s.p95},
          {"max_px", s.max}};
}

std::string sequence_frame_name(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.png", index);
  return name;
}

FrameSource folder_frames(const fs::path& folder) {
  return [folder](std::size_t index) -> std::optional<cv::Mat> {
    const fs::path file = folder / "frames" / sequence_frame_name(index);
    std::error_code ec;  // an unreadable path is reported by the reader, naming it
    if (!fs::exists(file, ec)) return std::nullopt;
    cv::Mat frame = io::read_image(file, io::ImageMode::kColor);
    if (frame.depth() != CV_8U) frame.release();
    return frame;
  };
}

FrameSource undistorted_frames(FrameSource source, const camera::PinholeCamera& camera) {
  if (camera.distortion().is_zero()) return source;
  const int w = camera.width(), h = camera.height();
  const camera::Intrinsics& k = camera.intrinsics();
  cv::Mat map_x(h, w, CV_32FC1), map_y(h, w, CV_32FC1);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const double yn = (r - k.cy) / k.fy;
      const Eigen::Vector2d xn((c - k.cx - k.skew * yn) / k.fx, yn);
      const Eigen::Vector2d p = camera.normalized_to_pixel(xn);
      map_x.at<float>(r, c) = static_cast<float>(p.x());
      map_y.at<float>(r, c) = static_cast<float>(p.y());
    }
  }
  return [source = std::move(source), map_x, map_y](std::size_t i) -> std::optional<cv::Mat> {
    std::optional<cv::Mat> frame = source(i);
    if (!frame || frame->empty()) return frame;
    cv::Mat out;
    cv::remap(*frame, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    return out;
  };
}

double SequenceEvaluationResult::frames_per_second() const {
  return tracking_seconds > 0 ? static_cast<double>(frames.size()) / tracking_seconds : 0.0;
}

namespace {

/// Appends frame `r`'s tip positions and errors against `head` (NaN when not visible).
void append_series(TipSeries& s, const FrameResult& r, const Eigen::Vector2d& head) {
  s.truth_x.push_back(head.x());
  s.truth_y.push_back(head.y());
  s.tracked_x.push_back(r.tip.x());
  s.tracked_y.push_back(r.tip.y());
  s.predicted_x.push_back(r.predicted_tip.x());
  s.predicted_y.push_back(r.predicted_tip.y());
  s.error_x.push_back(r.tip.x() - head.x());
  s.error_y.push_back(r.tip.y() - head.y());
  s.prediction_error_x.push_back(r.predicted_tip.x() - head.x());
  s.prediction_error_y.push_back(r.predicted_tip.y() - head.y());
}

}  // namespace

SequenceEvaluationResult evaluate_sequence(
    const FrameSource& frames, const std::vector<KinematicPrediction>& kinematics,
    const std::vector<EndoVisFrame>& truth, const SequenceEvaluationOptions& options,
    const std::function<void(std::size_t, const cv::Mat&, const FrameResult&)>& on_frame,
    const ProgressCallback& progress) {
  check_argument(!kinematics.empty(), "evaluate_sequence: no kinematic predictions");
  check_argument(static_cast<bool>(frames), "evaluate_sequence: no frame source");
  InstrumentTracker tracker(options.tracker);
  SequenceEvaluationResult out;
  out.ground_truth = !truth.empty();
  std::vector<double> tip_err, end_err, pred_err;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < kinematics.size(); ++i) {
    std::optional<cv::Mat> frame = frames(i);
    if (!frame) {
      ++out.missing_frames;
      frame = cv::Mat();
    }
    const FrameResult r = tracker.track(*frame, kinematics[i]);
    out.tracking_seconds += r.seconds;
    // A ground truth may label the tip without the shaft end (a plain tip CSV) or the reverse.
    const bool has_tip = i < truth.size() && truth[i].head.allFinite();
    const Eigen::Vector2d head = has_tip ? truth[i].head : Eigen::Vector2d(nan, nan);
    if (has_tip) {
      tip_err.push_back((r.tip - head).norm());
      pred_err.push_back((r.predicted_tip - head).norm());
    }
    if (i < truth.size() && truth[i].shaft_end.allFinite())
      end_err.push_back((r.state.end() - truth[i].shaft_end).norm());
    append_series(out.series, r, head);
    if (on_frame) on_frame(i, *frame, r);
    out.frames.push_back(r);
    report_progress(progress, i + 1, kinematics.size(), "tracking");
  }
  out.losses = tracker.losses();
  out.recoveries = tracker.recoveries();
  out.tip_error = error_stats(tip_err);
  out.shaft_end_error = error_stats(end_err);
  out.prediction_tip_error = error_stats(pred_err);
  return out;
}

nlohmann::json to_json(const SequenceEvaluationResult& r) {
  nlohmann::json j = {{"frames", r.frames.size()},
                      {"missing_frames", r.missing_frames},
                      {"losses", r.losses},
                      {"recoveries", r.recoveries},
                      {"frames_per_second", r.frames_per_second()},
                      {"ground_truth", r.ground_truth}};
  if (r.ground_truth) {
    j["tip_error"] = to_json(r.tip_error);
    j["shaft_end_error"] = to_json(r.shaft_end_error);
    j["prediction_tip_error"] = to_json(r.prediction_tip_error);
  }
  return j;
}

io::CsvTable tracked_table(const SequenceEvaluationResult& result) {
  io::CsvTable table;
  table.header = {"frame",   "status",     "tx",         "ty",        "hx",
                  "hy",      "theta",      "tip_x",      "tip_y",     "pred_tx",
                  "pred_ty", "pred_tip_x", "pred_tip_y", "coherence", "seconds"};
  for (std::size_t i = 0; i < result.frames.size(); ++i) {
    const FrameResult& r = result.frames[i];
    table.rows.push_back({static_cast<double>(i), static_cast<double>(static_cast<int>(r.status)),
                          r.state.tx, r.state.ty, r.state.hx, r.state.hy, r.state.theta, r.tip.x(),
                          r.tip.y(), r.predicted.tx, r.predicted.ty, r.predicted_tip.x(),
                          r.predicted_tip.y(), r.coherence, r.seconds});
  }
  return table;
}

namespace {
/// The model's outline: the distal end and the two long edges, drawn with their perspective taper
/// (ShaftState::half_width), up to 160 px along the axis.
void draw_model(cv::Mat& image, const ShaftState& s, const cv::Scalar& colour, int thickness) {
  if (!s.finite()) return;
  const Eigen::Vector2d a = s.axis(), n = s.side(), t = s.end();
  const double len = std::min(s.hy, 160.0);
  const double h0 = s.half_width(0.0), h1 = s.half_width(len);
  const Eigen::Vector2d corners[4] = {t + h0 * n, t + len * a + h1 * n, t + len * a - h1 * n,
                                      t - h0 * n};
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

/// `track synth`, `track DIR`: the tracking component on the command line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/sim/laparoscope_sequence.hpp"
#include "onlinesurg/tracking.hpp"
#include "plot.hpp"
#include "shard.hpp"

namespace onlinesurg::cli {
namespace {
namespace fs = std::filesystem;
using namespace onlinesurg::tracking;

/// `track synth`: the library's SyntheticOptions and the output folder.
struct SynthArgs {
  SyntheticOptions options;
  std::string output;
  bool render = false;  ///< --render: ray-traced by the simulator instead
  sim::LaparoscopeSequenceOptions rendered;
  bool rendered_no_specular = false;
  bool rendered_crossing = false;  ///< --crossing: sim::SecondInstrument with its defaults
};

struct TrackArgs {
  std::string input;
  std::string output;
  std::string robot;
  std::string joints;
  std::string sequences;  ///< --sequences DIR (batch mode)
  std::string shard;      ///< --shard K/N (batch mode)
  bool overlay = false;
  std::string gt;                 ///< --gt FILE (default DIR/ground_truth.csv)
  std::string gt_tool = "tool1";  ///< --gt-tool ID (pose annotation JSON)
};

/// kinematics.csv and ground_truth.csv rows of a rendered frame, in the undistorted image `ideal`
/// the tracker sees (NaN where the prediction does not project or the instrument is not visible).
std::pair<KinematicPrediction, EndoVisFrame> rendered_rows(const sim::LaparoscopeTruth& t,
                                                           const camera::PinholeCamera& ideal,
                                                           const robot::InstrumentGeometry& g) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ShaftAxis predicted{t.predicted_distal_end_mm, t.predicted_direction, g.shaft_radius_mm,
                            g.model_length_mm, t.predicted_tip_mm};
  KinematicPrediction k;
  k.time_s = t.time_s;
  k.k1 = {nan, nan};  // the tracker reports it as invalid input
  if (const auto p = project_axis(predicted, ideal, t.time_s)) k = *p;
  EndoVisFrame f{{nan, nan}, nan, {nan, nan}, nan};
  if (t.visible) f = {t.shaft_end_ideal_px, t.rotation_ideal_rad, t.tip_ideal_px, t.clasper_rad};
  return {k, f};
}

/// `track synth --render`: a ray-traced sequence (sim::LaparoscopeSequence) in the same layout,
/// with camera.yaml (the lens) so `track DIR` undistorts the frames.
void run_synth_rendered(const Context& context, const SynthArgs& a) {
  sim::LaparoscopeSequenceOptions o = a.rendered;
  o.frames = a.options.frames;
  o.seed = a.options.seed;
  o.effects.specular = !a.rendered_no_specular;
  if (a.rendered_crossing) o.second_instrument = sim::SecondInstrument{};
  require_valid(o, {{"frames", "--frames"},
                    {"motion_blur_subframes", "--blur"},
                    {"smoke", "--smoke"},
                    {"samples_per_side", "--samples"},
                    {"width", "--width"}});
  const sim::LaparoscopeSequence sequence(o);
  const camera::PinholeCamera& lens = sequence.camera();
  const camera::PinholeCamera ideal(lens.width(), lens.height(), lens.intrinsics(), {});
  SequenceFiles files;
  for (int i = 0; i < sequence.size(); ++i) {
    const auto [k, f] = rendered_rows(sequence.truth(i), ideal, o.instrument);
    files.kinematics.push_back(k);
    files.truth.push_back(f);
  }
  files.camera = lens;
  files.frame = [&](std::size_t i) { return sequence.render(static_cast<int>(i)).image; };
  OutputSet set(a.output, "track-synth", "kinematics.csv");
  write_sequence(set.staging_folder(), files, progress_bar(context));
  set.commit(OutputGuard{});
  const nlohmann::json result = {{"output", a.output},
                                 {"frames", sequence.size()},
                                 {"rendered", true},
                                 {"seed", o.seed},
                                 {"width", o.width},
                                 {"height", o.height},
                                 {"blur_subframes", o.effects.motion_blur_subframes},
                                 {"smoke", o.effects.smoke},
                                 {"specular", o.effects.specular},
                                 {"occlusion", o.effects.occlusion},
                                 {"crossing", o.second_instrument.has_value()}};
  emit(context, result, [&] {
    std::printf(
        "Wrote %d ray-traced frames (%dx%d, wide-angle lens in camera.yaml) with "
        "kinematics.csv and ground_truth.csv to %s\n",
        sequence.size(), o.width, o.height, a.output.c_str());
  });
}

void run_synth(const Context& context, const SynthArgs& a) {
  if (a.render) return run_synth_rendered(context, a);
  const SyntheticOptions& o = a.options;
  require_valid(o, {{"frames", "--frames"},
                    {"base_rotation_error_deg", "--base-rotation-error"},
                    {"base_translation_error_mm", "--base-translation-error"}});
  const std::string color = to_string(o.color);
  const SyntheticSequence sequence(o);
  // One set; frames of a longer previous run into the same folder are removed.
  OutputSet set(a.output, "track-synth", "kinematics.csv");
  write_sequence(set.staging_folder(), sequence, progress_bar(context));
  set.commit(OutputGuard{});
  nlohmann::json result = {{"output", a.output},
                           {"frames", sequence.size()},
                           {"color", color},
                           {"seed", o.seed},
                           {"width", 720},
                           {"height", 576},
                           {"joint_space", o.joint_space}};
  if (o.joint_space) {
    result["base_rotation_error_deg"] = o.base_rotation_error_deg;
    result["base_translation_error_mm"] = o.base_translation_error_mm;
  }
  emit(context, result, [&] {
    std::printf(
        "Wrote %d synthetic PAL frames (720x576, %s shaft) with kinematics.csv%s and "
        "ground_truth.csv to %s\n",
        sequence.size(), color.c_str(),
        o.joint_space ? ", joints.csv, robot.json (calibrated), robot_true.json" : "",
        a.output.c_str());
  });
}

/// A 900 × 360 line chart of series over frames (NaN gaps), with axes and a legend.
cv::Mat frame_chart(const std::string& title, const std::string& ylabel,
                    const std::vector<std::vector<double>>& series,
                    const std::vector<std::string>& names,
                    const std::vector<plot::Colour>& colours) {
  plot::LineChart chart{
      .title = title + "  [" + ylabel + "]", .x_label = "frame", .width = 900, .height = 360};
  for (std::size_t s = 0; s < series.size(); ++s)
    chart.series.push_back(plot::indexed_series(names[s], colours[s], series[s]));
  return plot::line_chart(chart);
}

/// Runs `read`; a bare InvalidArgument from the library (e.g. "joint values must be finite" for
/// readings of 1e308) becomes an InputError naming `file` (and `where` in it).
template <typename Read>
auto naming_file(const std::string& file, const std::string& where, const Read& read) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const InvalidArgument& e) {
    throw InputError(file, where + e.what());
  }
}

/// The name of frame `i` in DIR/frames and OUT/overlays.
std::string frame_name(std::size_t i) { return sequence_frame_name(i); }

/// The files `track DIR` writes into OUT (besides overlays/).
constexpr const char* kTrackOutputs[] = {"tracked.csv", "summary.json", "error_x.png",
                                         "error_y.png"};

/// The kinematic prediction of every frame: kinematics.csv, or joint readings through the robot
/// description's forward kinematics (3.3)-(3.5). Registers the files read in `guard` (and checks
/// the outputs in `out` against them before reading); `source` names them.
std::vector<KinematicPrediction> read_predictions(const TrackArgs& a, const fs::path& in,
                                                  const fs::path& out, OutputGuard& guard,
                                                  std::string& source) {
  const fs::path kinematics_path = in / "kinematics.csv";
  source = kinematics_path.string();
  if (a.robot.empty() && a.joints.empty()) return read_kinematics_csv(kinematics_path);
  check_argument(!a.robot.empty(), "track: --joints needs --robot FILE (the robot description)");
  const fs::path joints_path = a.joints.empty() ? in / "joints.csv" : fs::path(a.joints);
  guard.read(a.robot);
  guard.read(joints_path);
  for (const char* name : kTrackOutputs) guard.check(out / name);
  const HybridKinematics robot =
      naming_file(a.robot, "", [&] { return read_robot_description(a.robot); });
  const std::vector<JointReadings> joints = read_joint_csv(joints_path);
  check_argument(!joints.empty(), "'", joints_path.string(), "' has no frames");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<KinematicPrediction> kinematics;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const JointReadings& q = joints[i];
    const auto p = naming_file(joints_path.string(), detail::concat("frame ", i, ": "),
                               [&] { return robot.predict(q); });
    KinematicPrediction bad;
    bad.time_s = q.time_s;
    bad.k1 = {nan, nan};  // the tracker reports it as invalid input
    kinematics.push_back(p ? *p : bad);
  }
  source = joints_path.string() + " + " + a.robot;
  return kinematics;
}

/// The human form of `track DIR`'s summary.
void print_tracking(const SequenceEvaluationResult& r, const fs::path& out, bool overlay) {
  std::printf("Tracked %zu frames (%d missing) at %.0f frames/s; %d losses, %d recoveries\n",
              r.frames.size(), r.missing_frames, r.frames_per_second(), r.losses, r.recoveries);
  if (r.ground_truth) {
    const ErrorStats &tip = r.tip_error, &end = r.shaft_end_error, &pred = r.prediction_tip_error;
    std::printf("%-22s %8s %8s %8s %8s\n", "error [px]", "mean", "median", "p95", "max");
    std::printf("%-22s %8.2f %8.2f %8.2f %8.2f\n", "tip (tracked)", tip.mean, tip.median, tip.p95,
                tip.max);
    std::printf("%-22s %8.2f %8.2f %8.2f %8.2f\n", "shaft end (tracked)", end.mean, end.median,
                end.p95, end.max);
    std::printf("%-22s %8.2f %8.2f %8.2f %8.2f\n", "tip (prediction only)", pred.mean, pred.median,
                pred.p95, pred.max);
  }
  std::printf("Outputs in %s (tracked.csv, summary.json%s%s)\n", out.string().c_str(),
              r.ground_truth ? ", error_x.png, error_y.png" : "", overlay ? ", overlays/" : "");
}

/// The human form of `track --sequences`: a Markdown table of the sequences.
void print_sequences(const nlohmann::json& summary, const fs::path& outdir) {
  std::printf(
      "| sequence | frames | losses | recoveries | tip error mean px |\n|---|---|---|---|---|\n");
  for (const auto& r : summary["results"]) {
    const std::string name = r["name"].get<std::string>();
    if (r.contains("error")) {
      std::printf("| %s | failed: %s ||||\n", name.c_str(), r["error"].get<std::string>().c_str());
      continue;
    }
    const std::string tip =
        r.contains("tip_error") ? std::to_string(r["tip_error"]["mean_px"].get<double>()) : "-";
    std::printf("| %s | %d | %d | %d | %s |\n", name.c_str(), r["frames"].get<int>(),
                r["losses"].get<int>(), r["recoveries"].get<int>(), tip.c_str());
  }
  std::printf("%d sequence(s), %d failed; per-sequence folders and summary.json in %s\n",
              summary["sequences"].get<int>(), summary["failed"].get<int>(),
              outdir.string().c_str());
}

/// One sequence's result: the library's and the summary.json written.
struct TrackedSequence {
  SequenceEvaluationResult result;
  nlohmann::json summary;
};

/// Tracks the sequence in `in`, writes tracked.csv, summary.json, the error charts (and overlays)
/// into `out` as one set.
TrackedSequence track_sequence(const TrackArgs& a, const fs::path& in, const fs::path& out,
                               const ProgressCallback& progress) {
  const fs::path truth_path = a.gt.empty() ? in / "ground_truth.csv" : fs::path(a.gt);
  (void)io::list_folder(in);  // a missing or unreadable DIR is bad input, named
  OutputGuard guard;
  guard.read(in / "kinematics.csv");
  guard.read(truth_path);
  for (const char* name : kTrackOutputs) guard.check(out / name);
  std::string source;
  const std::vector<KinematicPrediction> kinematics = read_predictions(a, in, out, guard, source);
  check_argument(!kinematics.empty(), "'", source, "' has no frames");
  std::vector<EndoVisFrame> truth;
  std::error_code ec;  // an unreadable path is reported by the reader, naming it
  if (!a.gt.empty()) {
    truth = read_ground_truth(truth_path, a.gt_tool);  // a named file must exist
  } else if (fs::exists(truth_path, ec)) {
    truth = read_endovis_csv(truth_path);
  }
  for (std::size_t i = 0; i < kinematics.size(); ++i) guard.read(in / "frames" / frame_name(i));
  for (std::size_t i = 0; a.overlay && i < kinematics.size(); ++i)
    guard.check(out / "overlays" / frame_name(i));
  // One set: summary.json last; overlays or plots of a previous run not written now are removed.
  OutputSet set(out, "track", "summary.json");
  FrameSource frames = folder_frames(in);
  if (fs::exists(in / kSequenceCameraFile, ec)) {
    guard.read(in / kSequenceCameraFile);
    frames = undistorted_frames(std::move(frames), camera::read_camera(in / kSequenceCameraFile));
  }
  const SequenceEvaluationResult r = evaluate_sequence(
      frames, kinematics, truth, {},
      [&](std::size_t i, const cv::Mat& frame, const FrameResult& fr) {
        if (a.overlay && !frame.empty())
          io::write_image(set.stage(fs::path("overlays") / frame_name(i)), draw_overlay(frame, fr));
      },
      progress);
  io::write_csv(set.stage("tracked.csv"), tracked_table(r));
  const auto &gx = r.series.truth_x, &gy = r.series.truth_y, &tx = r.series.tracked_x,
             &ty = r.series.tracked_y, &px = r.series.predicted_x, &py = r.series.predicted_y,
             &ex = r.series.error_x, &ey = r.series.error_y, &pex = r.series.prediction_error_x,
             &pey = r.series.prediction_error_y;
  const plot::Colour green{40, 160, 40}, yellow{230, 170, 0}, blue{0, 80, 220};
  if (!truth.empty()) {
    // Fig. 3.6: positions (a, b) and errors (c, d) for x and y.
    for (const char axis : {'x', 'y'}) {
      const bool is_x = axis == 'x';
      cv::Mat top = frame_chart(std::string("tip ") + axis + ": ground truth, tracked, prediction",
                                "px", {is_x ? gx : gy, is_x ? tx : ty, is_x ? px : py},
                                {"ground truth", "tracked", "prediction"}, {green, yellow, blue});
      cv::Mat bottom = frame_chart(std::string("tip ") + axis + " error", "px",
                                   {is_x ? ex : ey, is_x ? pex : pey},
                                   {"tracked - truth", "prediction - truth"}, {yellow, blue});
      cv::Mat both;
      cv::vconcat(top, bottom, both);
      io::write_image(set.stage(std::string("error_") + axis + ".png"), both);
    }
  }
  nlohmann::json result = to_json(r);
  result["input"] = in.string();
  result["output"] = out.string();
  result["prediction_source"] = source;
  io::write_json(set.stage("summary.json"), result);
  set.commit(guard);
  return {r, result};
}

void run_track(const Context& context, const TrackArgs& a) {
  check_argument(a.shard.empty(),
                 "track: --shard splits a folder of sequences (--sequences DIR); one sequence is "
                 "not split, as the tracker carries its state (Kalman filter, pose, losses) from "
                 "frame to frame and a frame range started cold would track otherwise");
  const fs::path in = a.input;
  const fs::path out = a.output.empty() ? in / "tracking" : fs::path(a.output);
  const TrackedSequence t = track_sequence(a, in, out, progress_bar(context));
  emit(context, t.summary, [&] { print_tracking(t.result, out, a.overlay); });
}

/// Sequences of a folder: its sub-folders holding kinematics.csv, sorted by name.
std::vector<std::string> discover_sequences(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : io::list_folder(dir))
    if (entry.is_directory(ec) && fs::exists(entry.path() / "kinematics.csv", ec))
      names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  if (names.empty())
    throw InputError(dir.string(), "no sequences (sub-folders with kinematics.csv and frames/)");
  return names;
}

/// `track --sequences DIR -o OUT [--shard K/N]`: each sequence S into OUT/S (or
/// OUT/shard-K-of-N/S), one after the other; OUT/summary.json (written last) lists them.
void run_sequences(const Context& context, const TrackArgs& a) {
  check_argument(!a.output.empty(), "track: -o OUTDIR is required with --sequences");
  check_argument(a.input.empty(), "track: give either DIR or --sequences DIR, not both");
  check_argument(a.joints.empty(),
                 "track: --joints names one sequence's file; with --sequences "
                 "each sequence's joints.csv is read");
  check_argument(a.gt.empty(),
                 "track: --gt names one sequence's file; with --sequences each sequence's "
                 "ground_truth.csv is read");
  const ShardSpec shard = a.shard.empty() ? ShardSpec{} : parse_shard(a.shard);
  const std::vector<std::string> names = discover_sequences(a.sequences);
  check_argument(fs::weakly_canonical(a.output) != fs::weakly_canonical(a.sequences),
                 "-o must differ from --sequences");
  const fs::path outdir =
      shard.active() ? fs::path(a.output) / shard.folder_name() : fs::path(a.output);
  OutputGuard guard;
  for (const std::string& n : names)
    for (const char* f : {"kinematics.csv", "ground_truth.csv", "joints.csv"})
      guard.read(fs::path(a.sequences) / n / f);
  guard.read(a.robot);
  guard.check(outdir / "summary.json");
  const std::vector<std::size_t> mine = shard_positions(names.size(), shard);
  const ProgressCallback progress = progress_bar(context);
  nlohmann::json table = nlohmann::json::array();
  for (std::size_t done = 0; done < mine.size(); ++done) {
    const std::string& name = names[mine[done]];
    report_progress(progress, done, mine.size(), "sequences");
    try {
      nlohmann::json j = track_sequence(a, fs::path(a.sequences) / name, outdir / name, {}).summary;
      j["name"] = name;
      table.push_back(std::move(j));
    } catch (const std::exception& e) {
      table.push_back({{"name", name}, {"error", e.what()}});
    }
  }
  report_progress(progress, mine.size(), mine.size(), "sequences");
  nlohmann::json summary = track_batch_summary(std::move(table));
  if (shard.active()) {
    const nlohmann::json settings = {{"robot", a.robot}, {"overlay", a.overlay}};
    summary["shard"] = shard_json(shard, "track", names, settings);
  }
  create_output_folder(outdir);
  io::write_json(outdir / "summary.json", summary);
  const int failed = summary["failed"].get<int>();
  emit(context, summary, [&] {
    print_sequences(summary, outdir);
    print_pooled(summary);
  });
  if (failed > 0)
    throw std::runtime_error(detail::concat(failed, " of ", mine.size(), " sequence(s) failed"));
}

}  // namespace

nlohmann::json track_batch_summary(nlohmann::json results) {
  int failed = 0;
  std::int64_t frames = 0, missing = 0, losses = 0, recoveries = 0;
  std::map<std::string, std::vector<ErrorStats>> errors;
  for (const nlohmann::json& r : results) {
    const std::string source =
        "the result of sequence '" + io::json_get<std::string>(r, "name", "track results") + "'";
    if (r.contains("error")) {
      ++failed;
      continue;
    }
    frames += io::json_get<int>(r, "frames", source);
    missing += io::json_get<int>(r, "missing_frames", source);
    losses += io::json_get<int>(r, "losses", source);
    recoveries += io::json_get<int>(r, "recoveries", source);
    for (const char* key : {"tip_error", "shaft_end_error", "prediction_tip_error"}) {
      if (!r.contains(key)) continue;
      const nlohmann::json& e = r.at(key);
      errors[key].push_back({.count = io::json_get<int>(e, "frames", source),
                             .mean = io::json_get<double>(e, "mean_px", source),
                             .max = io::json_get<double>(e, "max_px", source)});
    }
  }
  nlohmann::json summary = {{"sequences", results.size()}, {"failed", failed}};
  summary["results"] = std::move(results);
  // Over all frames (each once), not an average of the sequences' means.
  nlohmann::json totals = {{"frames", frames},
                           {"missing_frames", missing},
                           {"losses", losses},
                           {"recoveries", recoveries}};
  for (const auto& [key, stats] : errors) totals[key] = to_json(pool_error_stats(stats));
  summary["totals"] = totals;
  return summary;
}

/// The options of `track synth --render` (sim::LaparoscopeSequenceOptions).
static void add_render_options(CLI::App& synth, SynthArgs& a) {
  sim::LaparoscopeSequenceOptions& r = a.rendered;
  synth.add_flag("--render", a.render,
                 "Ray-trace the sequence (instrument mesh, textured tissue, wide-angle lens; "
                 "writes camera.yaml)");
  synth.add_option("--blur", r.effects.motion_blur_subframes,
                   "Motion blur: sub-frames averaged per frame, 1 = none (--render)");
  synth.add_option("--smoke", r.effects.smoke, "Smoke haze opacity in [0, 1) (--render)");
  synth.add_flag("--occlusion", r.effects.occlusion,
                 "A tissue fold passes over the tip once (--render)");
  synth.add_flag("--no-specular", a.rendered_no_specular, "No highlights (--render)");
  synth.add_flag("--crossing", a.rendered_crossing,
                 "A second instrument crosses in front of the tip once (--render)");
  synth.add_option("--samples", r.samples_per_side,
                   "Samples per pixel side, n x n per pixel (--render)");
  synth.add_option("--width", r.width, "Image width, px (--render; default 720)");
  synth.add_option("--height", r.height, "Image height, px (--render; default 576)");
  synth.add_option("--threads", r.threads, "Render threads, 0 = all (--render)");
}

void add_tracking_commands(CLI::App& app, Context& context) {
  CLI::App* track =
      app.add_subcommand("track", "Hybrid kinematic + CCD instrument tracking (Sec. 3.2)");
  auto targs = std::make_shared<TrackArgs>();
  track->add_option(
      "dir", targs->input,
      "Sequence folder: frames/000000.png..., kinematics.csv, ground_truth.csv (optional)");
  track->add_option("-o,--output", targs->output, "Output folder (default DIR/tracking)");
  track->add_flag("--overlay", targs->overlay,
                  "Write overlays like Fig. 3.5 (prediction blue, tracked yellow)");
  track->add_option("--robot", targs->robot,
                    "Robot description JSON (both arms' DH tables, EndoWrist geometry, "
                    "base_to_base, camera): predict from joint readings instead of kinematics.csv");
  track->add_option("--joints", targs->joints,
                    "Joint CSV (time_s, e1..e10, c1..c6; default DIR/joints.csv), with --robot");
  track->add_option("--sequences", targs->sequences,
                    "Folder of sequence folders (batch mode): each sub-folder with kinematics.csv "
                    "is tracked into OUT/NAME; -o OUT is required");
  track->add_option("--gt", targs->gt,
                    "Ground truth to score against: EndoVis 2015 pose annotation JSON, a CSV with "
                    "a header (frame, tip_x, tip_y[, shaft_end_x, shaft_end_y, rotation, "
                    "clasper]) or the 6-column EndoVis CSV (default DIR/ground_truth.csv)");
  track->add_option("--gt-tool", targs->gt_tool,
                    "Instrument id in a pose annotation JSON (default tool1)");
  add_shard_option(*track, targs->shard);
  add_json_flag(*track, context);
  track->require_subcommand(0, 1);

  auto sargs = std::make_shared<SynthArgs>();
  CLI::App* synth = track->add_subcommand(
      "synth", "Write a synthetic PAL laparoscope sequence with ground truth");
  synth->add_option("-o,--output", sargs->output, "Output folder")->required();
  SyntheticOptions& o = sargs->options;
  // Ranges: SyntheticOptions::is_valid (run_synth); the error bounds below are the CLI's own
  // (is_valid has no upper bound).
  synth->add_option("--frames", o.frames, "Number of frames (25 frames/s)");
  std::vector<std::pair<std::string, ShaftColor>> colors;
  for (const ShaftColor c : {ShaftColor::kDarkGrey, ShaftColor::kBlack, ShaftColor::kBlue,
                             ShaftColor::kMetallic, ShaftColor::kGreen})
    colors.emplace_back(to_string(c), c);
  add_enum_option(*synth, "--color", o.color, colors,
                  "Shaft colour: dark-grey, black, blue, metallic, green");
  synth->add_option("--seed", o.seed, "Random seed")->check(seed_value());
  synth->add_flag("!--no-occlusion", o.occlusion, "No full occlusion");
  synth->add_flag("!--no-exit", o.exit_view, "No exit from the view");
  synth->add_flag("--joint-space", o.joint_space,
                  "Drive the instrument by a 6+4-joint robot and a camera robot; write joints.csv "
                  "and robot.json (calibrated, base-to-base off by the errors below)");
  synth
      ->add_option("--base-rotation-error", o.base_rotation_error_deg,
                   "Calibration error of the base-to-base transform, degrees (--joint-space)")
      ->check(in_range(0, 180));
  synth
      ->add_option("--base-translation-error", o.base_translation_error_mm,
                   "Calibration error of the base-to-base transform, mm (--joint-space)")
      ->check(in_range(0, 1e4));
  add_render_options(*synth, *sargs);
  add_json_flag(*synth, context);
  synth->callback([&context, sargs] { run_synth(context, *sargs); });

  track->callback([&context, targs, synth] {
    if (synth->parsed()) return;
    if (!targs->sequences.empty()) return run_sequences(context, *targs);
    check_argument(!targs->input.empty(),
                   "track: give a sequence folder DIR or the 'synth' subcommand");
    run_track(context, *targs);
  });
}

}  // namespace onlinesurg::cli

/// `demo`: the main job on the embedded default data. The camera core on the NanEye-like
/// calibration (lens inversion over the whole image, Table 3.1), then the depth chain of the
/// reference task (Fig. 1.6, step 4): the default projection pattern lit onto a simulated tissue
/// scene, seen by the micro stereo pair, reconstructed by census + belief propagation and scored
/// against the simulator's exact disparity (experiment::evaluate_simulated_pair, the same scoring
/// as `experiment gcp`). Then the reference task itself, the guided dissection program on
/// simulated devices (program::run_simulated_dissection: gesture, laparoscope following,
/// visual servoing, depth, guided cut), with its steps and transitions under "program" and its
/// page, report.html
/// (--no-program skips it).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "onlinesurg/camera.hpp"
#include "onlinesurg/experiment.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/program/simulated_run.hpp"
#include "report.hpp"

namespace onlinesurg::cli {
namespace {

struct DemoArgs {
  std::string output = "onlinesurg-demo";
  bool program = true;
};

/// A picture of the lens: a regular grid of undistorted lines drawn through the distortion model.
cv::Mat draw_lens_grid(const camera::PinholeCamera& cam) {
  const int scale = 2;
  cv::Mat image(cam.height() * scale, cam.width() * scale, CV_8UC3, cv::Scalar(30, 30, 30));
  const auto to_point = [&](const Eigen::Vector2d& p) {
    return cv::Point2d(p.x() * scale, p.y() * scale);
  };
  for (int i = -10; i <= 10; ++i) {
    for (int axis = 0; axis < 2; ++axis) {
      std::vector<cv::Point> line;
      for (int k = -200; k <= 200; ++k) {
        const double a = 0.12 * i;
        const double b = k / 100.0;
        const Eigen::Vector2d xn = axis == 0 ? Eigen::Vector2d(a, b) : Eigen::Vector2d(b, a);
        const Eigen::Vector2d px = cam.normalized_to_pixel(xn);
        if (cam.contains(px, -20.0) && xn.norm() < cam.distortion().monotonic_radius())
          line.push_back(to_point(px));
      }
      if (line.size() > 1)
        cv::polylines(image, line, false, cv::Scalar(80, 200, 255), 1, cv::LINE_AA);
    }
  }
  cv::putText(image, "undistorted grid seen through the NanEye-like lens", cv::Point(6, 16),
              cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return image;
}

/// The depth chain's colour maps and disparity, written into `write_to` (the staging folder) and
/// listed as in `output`.
std::vector<std::string> save_depth_chain(const experiment::SimulatedPairResult& chain,
                                          const std::filesystem::path& write_to,
                                          const std::filesystem::path& output) {
  // One colour range for the estimate and the truth: the truth's finite range (NaN != NaN).
  const cv::Mat& truth = chain.pair.truth;
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(truth, &lo, &hi, nullptr, nullptr, truth == truth);
  std::vector<std::string> files;
  const auto save = [&](const std::string& name, const cv::Mat& image) {
    io::write_image(write_to / name, image);
    files.push_back((output / name).string());
  };
  const cv::Mat& disparity = chain.runs[0].result.disparity;
  save("tissue_left.png", chain.pair.left_sensor);
  save("tissue_disparity.png", io::colorize_with_legend(disparity, "disparity [px]", lo, hi));
  save("tissue_disparity_truth.png",
       io::colorize_with_legend(truth, "true disparity [px]", lo, hi));
  save("tissue_disparity.pfm", disparity);
  return files;
}

/// The "depth_chain" object of demo.json: the run with GCPs, and the same without.
nlohmann::json depth_chain_json(const experiment::SimulatedPairResult& chain) {
  const experiment::MatcherRunResult& with = chain.runs[0];
  const experiment::MatcherRunResult& without = chain.runs[1];
  return {{"scene", "tissue, 8 mm, default pattern 125x125 / 7x7 / d = 8"},
          {"optimizer", "census + GCPs + belief propagation"},
          {"gcps", chain.pair.gcps.gcps.size()},
          {"gcp_median_error_px", chain.pair.gcp_median_error_px},
          {"without_gcps",
           {{"bad_1px_percent", without.metrics.bad_percent}, {"rms_px", without.metrics.rms}}},
          {"bad_1px_percent", with.metrics.bad_percent},
          {"rms_px", with.metrics.rms},
          {"invalid_percent", with.metrics.invalid_percent},
          {"evaluated_pixels", with.metrics.evaluated},
          {"render_seconds", chain.pair.render.seconds},
          {"stereo_seconds",
           chain.pair.undistort_seconds + chain.pair.gcps.seconds + with.result.seconds}};
}

void print_demo(const nlohmann::json& result, const std::string& output) {
  const nlohmann::json& cam = result["camera"];
  const nlohmann::json& depth = result["depth_chain"];
  std::printf("onlinesurg demo on %s\n", result["calibration"].get<std::string>().c_str());
  std::printf("  lens inversion: %zu/%zu pixels converged, max round-trip error %.3g px, %.2f ms\n",
              cam["converged"].get<std::size_t>(), cam["points"].get<std::size_t>(),
              cam["max_round_trip_px"].get<double>(), cam["seconds"].get<double>() * 1e3);
  std::printf("  stereo rig: baseline %.5f mm (Table 3.2)\n", cam["baseline_mm"].get<double>());
  std::printf("  Table 3.1 (f = 125 px), b = 1.2 mm:");
  for (const long d : result["table_3_1_f125"][0].get<std::vector<long>>()) std::printf(" %ld", d);
  std::printf(" px\n");
  std::printf(
      "  depth chain (pattern -> simulated tissue pair -> %zu decoded GCPs, median error %.2f px "
      "-> census + BP): bad > 1 px %.2f %%, RMS %.3f px over %d pixels (without GCPs %.2f %%, "
      "%.3f px); render %.0f ms, stereo %.0f ms\n",
      depth["gcps"].get<std::size_t>(), depth["gcp_median_error_px"].get<double>(),
      depth["bad_1px_percent"].get<double>(), depth["rms_px"].get<double>(),
      depth["evaluated_pixels"].get<int>(), depth["without_gcps"]["bad_1px_percent"].get<double>(),
      depth["without_gcps"]["rms_px"].get<double>(), depth["render_seconds"].get<double>() * 1e3,
      depth["stereo_seconds"].get<double>() * 1e3);
  if (result.contains("program")) {
    const nlohmann::json& p = result["program"];
    std::printf("  guided dissection program: %s after %.1f s simulated (%.2f s wall)\n",
                p["state"].get<std::string>().c_str(), p["simulated_seconds"].get<double>(),
                p["wall_seconds"].get<double>());
    for (const nlohmann::json& step : p["steps"]) {
      std::printf("    %d %-22s %-11s %6.2f s (%.3f s wall)  error %.4g %s\n",
                  step["number"].get<int>(), step["name"].get<std::string>().c_str(),
                  step["outcome"].get<std::string>().c_str(), step["seconds"].get<double>(),
                  step["wall_seconds"].get<double>(), step["error"].get<double>(),
                  step["error_unit"].get<std::string>().c_str());
    }
    const nlohmann::json& f = p["follow"];
    if (f["frames"].get<int>() > 0) {
      std::printf(
          "    laparoscope following: %d frames (%d tracked), tip error %.2f px RMS, centring "
          "error %.2f px at the end; render %.2f s wall\n",
          f["frames"].get<int>(), f["tracked_frames"].get<int>(),
          f["tip_error_rms_px"].get<double>(),
          f["final_centre_error_px"].is_number() ? f["final_centre_error_px"].get<double>() : NAN,
          f["render_seconds"].get<double>());
    }
    std::printf("    cut deviation %.4f mm RMS, %.4f mm max over %.1f mm\n",
                p["cut"]["rms_mm"].get<double>(), p["cut"]["max_mm"].get<double>(),
                p["cut"]["length_mm"].get<double>());
  }
  std::printf("  wrote %s/ (%slens_grid.png, tissue_*.png, tissue_disparity.pfm, demo.json)\n",
              output.c_str(), result.contains("program") ? "report.html, " : "");
}

void run_demo(const Context& context, const DemoArgs& args) {
  namespace fs = std::filesystem;
  const fs::path calibration = data_file("calibration/naneye_stereo.yaml");
  OutputGuard guard;
  guard.read(calibration);
  // One set: demo.json moved in last, after the pictures.
  OutputSet set(args.output, "demo", "demo.json");
  const camera::StereoRig rig = camera::read_stereo_rig(calibration);
  const auto progress = progress_bar(context);

  // 1. Lens inversion over every pixel of the image, with the round-trip error in pixels.
  const experiment::LensInversionResult lens = experiment::invert_lens_over_image(rig.left);
  report_progress(progress, 1, 4, "demo");

  // 2. Table 3.1 (the library's default design grid: f = 125 px, ERRATA) and a picture of the lens.
  const camera::StereoDesignOptions design;
  const camera::DisparityTable table =
      camera::disparity_table(design.focal_px, design.baselines_mm, design.distances_mm);
  io::write_image(set.stage("lens_grid.png"), draw_lens_grid(rig.left));
  report_progress(progress, 2, 4, "demo");

  // 3. The depth chain of the reference task: the default pattern on the simulated tissue at 8 mm,
  // census + BP with and without the pattern's GCPs, scored on the visibility mask.
  experiment::SimulatedPairOptions options;  // the tissue scene at 8 mm, no noise
  options.runs = experiment::depth_chain_runs();
  const auto pattern = std::make_shared<const pattern::Pattern>(
      pattern::read_pattern(data_file("pattern/pattern_125_7_8.png")));
  const experiment::SimulatedPairResult chain =
      experiment::evaluate_simulated_pair(*pattern, options);
  report_progress(progress, 3, 4, "demo");
  std::vector<std::string> outputs{(fs::path(args.output) / "lens_grid.png").string()};
  for (const std::string& f : save_depth_chain(chain, set.staging_folder(), args.output))
    outputs.push_back(f);
  report_progress(progress, 4, 4, "demo");

  nlohmann::json camera_json = experiment::to_json(lens);
  camera_json["baseline_mm"] = rig.baseline();
  nlohmann::json result = {{"calibration", calibration.string()},
                           {"camera", camera_json},
                           {"table_3_1_f125", table.rounded},
                           {"depth_chain", depth_chain_json(chain)},
                           {"outputs", outputs}};
  if (args.program) {  // 5. the reference task: the guided dissection program, closed loop
    const program::SimulatedDissectionOptions program_options;
    const program::SimulatedDissectionRun run =
        program::run_simulated_dissection(program_options, pattern);
    result["program"] = program::to_json(run);
    io::write_file_atomic(set.stage("report.html"),
                          dissection_report_html(
                              run, program_options,
                              "onlinesurg demo: the embedded calibration, the default pattern, the "
                              "simulated tissue, simulated devices"));
    result["outputs"].push_back((fs::path(args.output) / "report.html").string());
  }
  io::write_json(set.stage("demo.json"), result);
  set.commit(guard);
  emit(context, result, [&] { print_demo(result, args.output); });
}

}  // namespace

void add_demo_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* demo = app.add_subcommand("demo", "Run the main job on the embedded default data");
  demo->add_option("-o,--output", args->output, "Output folder");
  demo->add_flag("--program,!--no-program", args->program,
                 "Run the guided dissection program on simulated devices (\"program\" in "
                 "demo.json, report.html); --no-program runs the component chain only");
  add_json_flag(*demo, context);
  demo->callback([&context, args] { run_demo(context, *args); });
}

}  // namespace onlinesurg::cli

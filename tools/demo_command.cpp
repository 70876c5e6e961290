/// `demo`: the main job on the embedded default data. The camera core on the NanEye-like
/// calibration (lens inversion over the whole image, Table 3.1), then the depth chain of the
/// reference task (Fig. 1.6, step 4): the default projection pattern lit onto a simulated tissue
/// scene, seen by the micro stereo pair, reconstructed by census + belief propagation and scored
/// against the simulator's exact disparity. Grows as the other steps are wired.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "onlinesurg/camera.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/sim.hpp"
#include "onlinesurg/stereo.hpp"

namespace onlinesurg::cli {
namespace {

struct DemoArgs {
  std::string output = "onlinesurg-demo";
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

struct DepthChain {
  stereo::DisparityMetrics metrics;          ///< with the pattern's GCPs (the reference task)
  stereo::DisparityMetrics metrics_no_gcps;  ///< the same pair without GCPs
  std::size_t gcps = 0;
  double gcp_median_error_px = 0.0;
  double render_seconds = 0.0;
  double stereo_seconds = 0.0;
  std::vector<std::string> files;
};

/// Pattern → simulated NanEye pair of the tissue scene at 8 mm → census + BP → metrics vs the
/// exact ground truth. The simulator's disparity grid is the undistorted left image for this ideal
/// rig (R = I), which is what stereo::undistort_pair produces.
/// Writes the maps into `write_to` (the staging folder) and lists them as in `output`.
DepthChain run_depth_chain(const std::filesystem::path& write_to,
                           const std::filesystem::path& output, const ProgressCallback& progress) {
  DepthChain chain;
  const camera::StereoRig rig = sim::naneye_stereo_rig();
  const pattern::Pattern projected =
      pattern::read_pattern(data_file("pattern/pattern_125_7_8.png"));
  const sim::Scene scene = sim::make_scene({.kind = sim::SceneKind::kTissue, .distance_mm = 8.0});
  const sim::Projector projector = sim::Projector::with_camera_lens(rig.left, projected.cells);
  const sim::StereoRenderer renderer(rig, {.samples_per_pixel = 4, .seed = 1});
  const sim::StereoFrame frame = renderer.render(scene, &projector);
  chain.render_seconds = frame.summary.seconds;
  report_progress(progress, 2, 4, "demo");

  Stopwatch watch;
  const stereo::StereoInput input =
      stereo::undistort_pair(rig, {frame.left.image, frame.right.image, {}});
  const stereo::PatternGcpResult gcps =
      stereo::gcps_from_pattern(input.left, input.right, projected);
  const stereo::StereoResult result =
      stereo::compute_disparity({input.left, input.right, gcps.gcps}, stereo::StereoOptions{});
  chain.stereo_seconds = watch.seconds();
  chain.metrics = stereo::evaluate_disparity(result.disparity, frame.disparity, 1.0);
  chain.gcps = gcps.gcps.size();
  std::vector<double> errors;
  for (const auto& g : gcps.gcps) {
    const float truth = frame.disparity.at<float>(static_cast<int>(std::lround(g.y)),
                                                  static_cast<int>(std::lround(g.x)));
    if (std::isfinite(truth)) errors.push_back(std::abs(g.disparity - truth));
  }
  if (!errors.empty()) {
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    chain.gcp_median_error_px = errors[errors.size() / 2];
  }
  const stereo::StereoResult plain = stereo::compute_disparity(input, stereo::StereoOptions{});
  chain.metrics_no_gcps = stereo::evaluate_disparity(plain.disparity, frame.disparity, 1.0);
  report_progress(progress, 3, 4, "demo");

  // One colour range for the estimate and the truth: the truth's finite range (NaN != NaN).
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(frame.disparity, &lo, &hi, nullptr, nullptr, frame.disparity == frame.disparity);
  const auto save = [&](const std::string& name, const cv::Mat& image) {
    io::write_image(write_to / name, image);
    chain.files.push_back((output / name).string());
  };
  save("tissue_left.png", frame.left.image);
  save("tissue_disparity.png",
       io::colorize_with_legend(result.disparity, "disparity [px]", lo, hi));
  save("tissue_disparity_truth.png",
       io::colorize_with_legend(frame.disparity, "true disparity [px]", lo, hi));
  save("tissue_disparity.pfm", result.disparity);
  return chain;
}

void run_demo(const Context& context, const DemoArgs& args) {
  namespace fs = std::filesystem;
  const fs::path calibration = data_file("calibration/naneye_stereo.yaml");
  OutputGuard guard;
  guard.read(calibration);
  // One set: demo.json moved in last, after the pictures.
  OutputSet set(args.output, "demo", "demo.json");
  const camera::StereoRig rig = camera::read_stereo_rig(calibration);
  const camera::PinholeCamera& cam = rig.left;
  const auto progress = progress_bar(context);

  // 1. Lens inversion over every pixel of the image, with the round-trip error in pixels.
  std::vector<Eigen::Vector2d> distorted;
  for (int v = 0; v < cam.height(); ++v) {
    for (int u = 0; u < cam.width(); ++u) distorted.push_back(cam.pixel_to_distorted({u, v}));
  }
  std::vector<Eigen::Vector2d> normalized(distorted.size());
  Stopwatch watch;
  const camera::UndistortSummary summary =
      camera::undistort_points(cam.distortion(), distorted, normalized);
  const double seconds = watch.seconds();
  double max_round_trip_px = 0.0;
  for (std::size_t i = 0; i < distorted.size(); ++i) {
    max_round_trip_px =
        std::max(max_round_trip_px,
                 (cam.normalized_to_pixel(normalized[i]) - cam.ideal_pixel(distorted[i])).norm());
  }
  report_progress(progress, 1, 4, "demo");

  // 2. Table 3.1 (f = 125 px, ERRATA) and a picture of the lens.
  const double baselines[] = {1.2, 1.5, 2.0, 3.0};
  const double distances[] = {2, 4, 6, 8, 10, 15};
  const camera::DisparityTable table = camera::disparity_table(125.0, baselines, distances);
  const fs::path grid_png = fs::path(args.output) / "lens_grid.png";
  io::write_image(set.stage("lens_grid.png"), draw_lens_grid(cam));

  // 3. The depth chain of the reference task.
  const DepthChain depth = run_depth_chain(set.staging_folder(), args.output, progress);
  report_progress(progress, 4, 4, "demo");
  std::vector<std::string> outputs{grid_png.string()};
  outputs.insert(outputs.end(), depth.files.begin(), depth.files.end());

  const nlohmann::json result = {{"calibration", calibration.string()},
                                 {"camera",
                                  {{"points", summary.points},
                                   {"converged", summary.converged},
                                   {"max_round_trip_px", max_round_trip_px},
                                   {"seconds", seconds},
                                   {"baseline_mm", rig.baseline()}}},
                                 {"table_3_1_f125", table.rounded},
                                 {"depth_chain",
                                  {{"scene", "tissue, 8 mm, default pattern 125x125 / 7x7 / d = 8"},
                                   {"optimizer", "census + GCPs + belief propagation"},
                                   {"gcps", depth.gcps},
                                   {"gcp_median_error_px", depth.gcp_median_error_px},
                                   {"without_gcps",
                                    {{"bad_1px_percent", depth.metrics_no_gcps.bad_percent},
                                     {"rms_px", depth.metrics_no_gcps.rms}}},
                                   {"bad_1px_percent", depth.metrics.bad_percent},
                                   {"rms_px", depth.metrics.rms},
                                   {"invalid_percent", depth.metrics.invalid_percent},
                                   {"evaluated_pixels", depth.metrics.evaluated},
                                   {"render_seconds", depth.render_seconds},
                                   {"stereo_seconds", depth.stereo_seconds}}},
                                 {"outputs", outputs}};
  io::write_json(set.stage("demo.json"), result);
  set.commit(guard);
  emit(context, result, [&] {
    std::printf("onlinesurg demo on %s\n", calibration.string().c_str());
    std::printf(
        "  lens inversion: %zu/%zu pixels converged, max round-trip error %.3g px, %.2f ms\n",
        summary.converged, summary.points, max_round_trip_px, seconds * 1e3);
    std::printf("  stereo rig: baseline %.5f mm (Table 3.2)\n", rig.baseline());
    std::printf("  Table 3.1 (f = 125 px), b = 1.2 mm:");
    for (const long d : table.rounded[0]) std::printf(" %ld", d);
    std::printf(" px\n");
    std::printf(
        "  depth chain (pattern -> simulated tissue pair -> %zu decoded GCPs, median error %.2f px "
        "-> census + BP): bad > 1 px %.2f %%, RMS %.3f px over %d pixels (without GCPs %.2f %%, "
        "%.3f px); render %.0f ms, stereo %.0f ms\n",
        depth.gcps, depth.gcp_median_error_px, depth.metrics.bad_percent, depth.metrics.rms,
        depth.metrics.evaluated, depth.metrics_no_gcps.bad_percent, depth.metrics_no_gcps.rms,
        depth.render_seconds * 1e3, depth.stereo_seconds * 1e3);
    std::printf("  wrote %s/ (lens_grid.png, tissue_*.png, tissue_disparity.pfm, demo.json)\n",
                args.output.c_str());
  });
}

}  // namespace

void add_demo_command(CLI::App& app, Context& context) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* demo = app.add_subcommand("demo", "Run the main job on the embedded default data");
  demo->add_option("-o,--output", args->output, "Output folder")->capture_default_str();
  add_json_flag(*demo, context);
  demo->callback([&context, args] { run_demo(context, *args); });
}

}  // namespace onlinesurg::cli

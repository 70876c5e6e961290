/// `demo`: the main job on the embedded default data. Grows as components land: for now the
/// camera core on the NanEye-like calibration (lens inversion over the whole image, Table 3.1).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "onlinesurg/camera.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"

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

void run_demo(const Context& context, const DemoArgs& args) {
  namespace fs = std::filesystem;
  fs::create_directories(args.output);
  const fs::path calibration = data_file("calibration/naneye_stereo.yaml");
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
  report_progress(progress, 1, 2, "demo: camera");

  // 2. Table 3.1 (f = 125 px, ERRATA) and the rig's own design numbers (f = 216 px).
  const double baselines[] = {1.2, 1.5, 2.0, 3.0};
  const double distances[] = {2, 4, 6, 8, 10, 15};
  const camera::DisparityTable table = camera::disparity_table(125.0, baselines, distances);
  const fs::path grid_png = fs::path(args.output) / "lens_grid.png";
  io::write_image(grid_png, draw_lens_grid(cam));
  report_progress(progress, 2, 2, "demo: camera");

  const nlohmann::json result = {{"calibration", calibration.string()},
                                 {"camera",
                                  {{"points", summary.points},
                                   {"converged", summary.converged},
                                   {"max_round_trip_px", max_round_trip_px},
                                   {"seconds", seconds},
                                   {"baseline_mm", rig.baseline()}}},
                                 {"table_3_1_f125", table.rounded},
                                 {"outputs", {grid_png.string()}}};
  io::write_json(fs::path(args.output) / "demo.json", result);
  emit(context, result, [&] {
    std::printf("onlinesurg demo on %s\n", calibration.string().c_str());
    std::printf(
        "  lens inversion: %zu/%zu pixels converged, max round-trip error %.3g px, %.2f ms\n",
        summary.converged, summary.points, max_round_trip_px, seconds * 1e3);
    std::printf("  stereo rig: baseline %.5f mm (Table 3.2)\n", rig.baseline());
    std::printf("  Table 3.1 (f = 125 px), b = 1.2 mm:");
    for (const long d : table.rounded[0]) std::printf(" %ld", d);
    std::printf(" px\n  wrote %s and %s\n", grid_png.string().c_str(),
                (fs::path(args.output) / "demo.json").string().c_str());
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

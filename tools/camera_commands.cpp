/// `undistort`, `distort`, `stereo-design`: the camera component on the command line.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/camera.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/csv.hpp"

namespace onlinesurg::cli {
namespace {

struct PointsArgs {
  std::string camera;
  std::string points;
  std::string output;
  bool pixels = false;
};

/// `undistort` or `distort`: the points options, --json, and `run` on them.
void add_points_command(CLI::App& app, Context& context, const char* name, const char* description,
                        void (*run)(const Context&, const PointsArgs&)) {
  auto args_ptr = std::make_shared<PointsArgs>();
  PointsArgs& args = *args_ptr;
  CLI::App& command = *app.add_subcommand(name, description);
  command
      .add_option("--camera", args.camera,
                  "Calibration, OpenCV YAML (camera_matrix, distortion_coefficients, "
                  "image_width, image_height; a stereo file gives its left camera)")
      ->required();
  command.add_option("--points", args.points, "CSV with one point per line, header optional")
      ->required();
  command.add_option("-o,--output", args.output,
                     "Output CSV (default: stdout); written atomically");
  command.add_flag("--pixels", args.pixels,
                   "Undistorted side in pixels with the same K instead of normalised x,y");
  add_json_flag(command, context);
  command.callback([&context, args_ptr, run] { run(context, *args_ptr); });
}

/// The camera and the points of `undistort` / `distort`, once -o is known not to overwrite an
/// input.
struct PointsInput {
  camera::PinholeCamera cam;
  std::vector<Eigen::Vector2d> points;
};

PointsInput read_points_input(const PointsArgs& args) {
  if (!args.output.empty()) check_output_is_not_input(args.output, {args.camera, args.points});
  PointsInput in{camera::read_camera_or_left(args.camera), {}};
  const io::CsvTable table = io::read_csv(args.points, {.expected_columns = 2});
  in.points.reserve(table.rows.size());
  for (const std::vector<double>& row : table.rows) in.points.emplace_back(row[0], row[1]);
  return in;
}

void write_points(const Context& context, const PointsArgs& args, const io::CsvTable& table,
                  nlohmann::json summary) {
  if (!args.output.empty()) {
    io::write_csv(args.output, table);
    summary["output"] = args.output;
  } else if (!context.json) {
    std::cout << io::format_csv(table);
  } else {
    summary["points"] = table.rows;
  }
  if (context.json) std::cout << summary.dump(2) << std::endl;
}

void run_undistort(const Context& context, const PointsArgs& args) {
  const PointsInput in = read_points_input(args);
  const camera::PinholeCamera& cam = in.cam;
  std::vector<Eigen::Vector2d> distorted(in.points.size());
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    distorted[i] = cam.pixel_to_distorted(in.points[i]);
  }
  std::vector<Eigen::Vector2d> normalized(distorted.size());
  const camera::UndistortSummary s =
      camera::undistort_points(cam.distortion(), distorted, normalized);
  io::CsvTable out;
  out.header =
      args.pixels ? std::vector<std::string>{"u", "v"} : std::vector<std::string>{"x", "y"};
  std::size_t first_failure = 0;
  for (std::size_t i = 0; i < normalized.size(); ++i) {
    if (!normalized[i].allFinite() && first_failure == 0) first_failure = i + 1;
    const Eigen::Vector2d p =
        args.pixels ? cam.ideal_pixel(normalized[i]) : normalized[i];  // NaN stays NaN
    out.rows.push_back({p.x(), p.y()});
  }
  nlohmann::json summary = {
      {"points", s.points},
      {"converged", s.converged},
      {"failed", s.failed},
      {"max_residual_px", s.max_residual * std::max(cam.intrinsics().fx, cam.intrinsics().fy)}};
  write_points(context, args, out, summary);
  if (s.failed > 0) {
    throw std::runtime_error(
        detail::concat(s.failed, " point(s) could not be undistorted (outside the invertible lens ",
                       "region), the first is point ", first_failure, "; written as NaN"));
  }
}

void run_distort(const Context& context, const PointsArgs& args) {
  const PointsInput in = read_points_input(args);
  const camera::PinholeCamera& cam = in.cam;
  std::vector<Eigen::Vector2d> normalized(in.points.size());
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const Eigen::Vector2d& p = in.points[i];
    normalized[i] = args.pixels ? cam.pixel_to_distorted(p) : p;  // K⁻¹ of an ideal pixel
  }
  std::vector<Eigen::Vector2d> distorted(normalized.size());
  const camera::DistortSummary s = camera::distort_points(cam.distortion(), normalized, distorted);
  io::CsvTable out;
  out.header = {"u", "v"};
  for (const Eigen::Vector2d& xd : distorted) {
    const Eigen::Vector2d uv = cam.ideal_pixel(xd);  // NaN stays NaN
    out.rows.push_back({uv.x(), uv.y()});
  }
  write_points(context, args, out, {{"points", s.points}, {"failed", s.failed}});
  if (s.failed > 0) {
    throw std::runtime_error(detail::concat(
        s.failed, " point(s) could not be distorted (not finite, or beyond the lens's monotonic ",
        "radius where the distortion turns back), the first is point ", s.first_failure,
        "; written as NaN"));
  }
}

void run_stereo_design(const Context& context, const camera::StereoDesignOptions& o) {
  require_valid(o, {{"focal_px", "--focal"},
                    {"baselines_mm", "--baselines"},
                    {"distances_mm", "--distances"},
                    {"disparity_error_px", "--disparity-error"},
                    {"field_of_view_deg", "--fov"}});
  const double focal = o.focal_px;
  const std::vector<double>& baselines = o.baselines_mm;
  const std::vector<double>& distances = o.distances_mm;
  const double disparity_error = o.disparity_error_px;
  const double fov_deg = o.field_of_view_deg;
  const camera::DisparityTable table = camera::disparity_table(focal, baselines, distances);
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < baselines.size(); ++i) {
    nlohmann::json errors = nlohmann::json::array();
    nlohmann::json linear = nlohmann::json::array();
    for (const double z : distances) {
      errors.push_back(camera::depth_error(z, focal, baselines[i], disparity_error));
      linear.push_back(camera::depth_error_linear(z, focal, baselines[i], disparity_error));
    }
    rows.push_back({{"baseline_mm", baselines[i]},
                    {"disparity_px", table.disparity[i]},
                    {"disparity_rounded_px", table.rounded[i]},
                    {"depth_error_mm", errors},
                    {"depth_error_linear_mm", linear},
                    {"overlap_distance_mm",
                     camera::overlap_distance(baselines[i], fov_deg * std::numbers::pi / 180)}});
  }
  const nlohmann::json result = {{"focal_px", focal},
                                 {"distances_mm", distances},
                                 {"disparity_error_px", disparity_error},
                                 {"fov_deg", fov_deg},
                                 {"baselines", rows}};
  emit(context, result, [&] {
    std::printf(
        "Disparity in px (Table 3.1), f = %g px; rows baseline [mm], columns distance [mm]\n",
        focal);
    std::printf("%8s", "b \\ z");
    for (const double z : distances) std::printf("%8g", z);
    std::printf("\n");
    for (std::size_t i = 0; i < baselines.size(); ++i) {
      std::printf("%8g", baselines[i]);
      for (const long d : table.rounded[i]) std::printf("%8ld", d);
      std::printf("\n");
    }
    std::printf("\nDepth error in mm for a disparity error of %g px, (3.32) exact\n",
                disparity_error);
    std::printf("%8s", "b \\ z");
    for (const double z : distances) std::printf("%8g", z);
    std::printf("%12s\n", "overlap@z");
    for (const auto& row : rows) {
      std::printf("%8g", row["baseline_mm"].get<double>());
      for (const auto& e : row["depth_error_mm"]) std::printf("%8.3f", e.get<double>());
      std::printf("%10.3f mm\n", row["overlap_distance_mm"].get<double>());
    }
  });
}

}  // namespace

void add_camera_commands(CLI::App& app, Context& context) {
  add_points_command(app, context, "undistort",
                     "Distorted pixels u,v -> undistorted normalised x,y (or pixels)",
                     run_undistort);
  add_points_command(app, context, "distort",
                     "Undistorted normalised x,y (or pixels with --pixels) -> distorted pixels u,v",
                     run_distort);

  auto design = std::make_shared<camera::StereoDesignOptions>();
  CLI::App* stereo_design =
      app.add_subcommand("stereo-design", "Disparity (Table 3.1) and depth error (3.32) tables");
  stereo_design->add_option("--focal", design->focal_px, "Focal length in px (Table 3.1 uses 125)")
      ->check(positive(1e7));
  stereo_design->add_option("--baselines", design->baselines_mm, "Baselines in mm")
      ->delimiter(',')
      ->check(positive(1e6));
  stereo_design->add_option("--distances", design->distances_mm, "Distances in mm")
      ->delimiter(',')
      ->check(positive(1e9));
  stereo_design
      ->add_option("--disparity-error", design->disparity_error_px, "Correspondence error in px")
      ->check(positive(1e6));
  stereo_design
      ->add_option("--fov", design->field_of_view_deg,
                   "Field of view in degrees, for the overlap distance (3.33)")
      ->check(in_range(1e-6, 179.999));
  add_json_flag(*stereo_design, context);
  stereo_design->callback([&context, design] { run_stereo_design(context, *design); });
}

}  // namespace onlinesurg::cli

/// `simulate`: the ray-traced micro stereo endoscope on the command line (dissertation Sec. 3.3.3).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/sim.hpp"

namespace onlinesurg::cli {
namespace {

/// Largest image side simulate renders (--resolution, or the calibration's size without it).
constexpr int kMaxRenderSide = 4096;

/// `simulate`: the library's ProceduralOptions (built-in scenes), RenderOptions and
/// CalibrationPerturbation, bound field by field, and what only the command has.
struct SimulateArgs {
  std::string scene = sim::to_string(sim::ProceduralOptions{}.kind);
  sim::ProceduralOptions procedural;  ///< --distance, --tilt (the kind comes from --scene)
  std::string pattern;
  int pattern_size = 0;             // 0 = the embedded default pattern
  int brightness = 1;               ///< projector level (ProjectorPlacement::level_intensity)
  double projector_rotation = 0.0;  ///< added to the scene's projector rotation, degrees
  bool no_projector = false;
  sim::RenderOptions render;
  int resolution = 0;
  std::string calibration;
  /// --perturb-*; the rotation is given in degrees, the seed is --seed + 1000.
  sim::CalibrationPerturbation perturbation;
  double perturb_rotation_deg =
      sim::CalibrationPerturbation{}.rotation_rad * 180.0 / std::numbers::pi;
  std::string output;
};

/// The calibration's own size is rendered without --resolution: the same cap applies to it.
void check_render_size(const camera::StereoRig& rig, const std::filesystem::path& calibration) {
  for (const camera::PinholeCamera* cam : {&rig.left, &rig.right}) {
    if (cam->width() > kMaxRenderSide || cam->height() > kMaxRenderSide) {
      throw InputError(calibration.string(),
                       detail::concat("the calibration is ", cam->width(), "x", cam->height(),
                                      " px, more than the render cap of ", kMaxRenderSide,
                                      " px a side (render smaller with --resolution N)"));
    }
  }
}

cv::Mat load_pattern(const std::filesystem::path& path) {
  cv::Mat image = io::read_image(path, io::ImageMode::kGray);
  if (image.depth() != CV_8U)
    throw InputError(path.string(), "the pattern must be an 8-bit image (one pixel per cell)");
  return image;
}

/// Every file simulate writes into OUT (sim::write_stereo_frame's files and simulation.json).
constexpr const char* kSimulateOutputs[] = {"left.png",           "right.png",
                                            "depth_left.pfm",     "depth_right.pfm",
                                            "disparity.pfm",      "disparity.png",
                                            "visible_right.png",  "cells_left.pfm",
                                            "cells_right.pfm",    "cells_left.png",
                                            "cells_right.png",    "pattern.png",
                                            "calibration.yaml",   "calibration_true.yaml",
                                            "rectification.yaml", "simulation.json"};

/// Registers the mesh and texture files a (parsed, valid) scene JSON names, relative to its folder.
void read_scene_inputs(OutputGuard& guard, const io::Json& scene,
                       const std::filesystem::path& base) {
  const auto file = [&](const io::Json& j) {
    if (j.is_object() && j.contains("file") && j["file"].is_string()) {
      const std::filesystem::path f = j["file"].get<std::string>();
      guard.read(f.is_relative() ? base / f : f);
    }
  };
  if (!scene.contains("objects") || !scene["objects"].is_array()) return;
  for (const io::Json& object : scene["objects"]) {
    file(object);
    if (object.is_object() && object.contains("material") && object["material"].is_object() &&
        object["material"].contains("texture"))
      file(object["material"]["texture"]);
  }
}

/// The rig to render: the calibration, at --resolution when given (else capped at its own size).
camera::StereoRig render_rig(const SimulateArgs& a, const std::filesystem::path& calibration) {
  camera::StereoRig rig = camera::read_stereo_rig(calibration);
  if (a.resolution == 0) {
    check_render_size(rig, calibration);
    return rig;
  }
  return camera::StereoRig{rig.left.resized(a.resolution, a.resolution),
                           rig.right.resized(a.resolution, a.resolution), rig.T_right_left};
}

/// The built-in scene of --scene, or the scene JSON it names (whose meshes and textures become
/// inputs no output may overwrite).
sim::SceneDescription scene_description(const SimulateArgs& a, OutputGuard& guard,
                                        const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  sim::SceneDescription description;
  if (const std::optional<sim::SceneKind> kind = sim::parse_scene_kind(a.scene)) {
    sim::ProceduralOptions procedural = a.procedural;
    procedural.kind = *kind;
    description.scene = sim::make_scene(procedural);
    return description;
  }
  const io::Json scene = io::read_json(a.scene);
  description = sim::parse_scene(scene, fs::path(a.scene).parent_path(), a.scene);
  read_scene_inputs(guard, scene, fs::path(a.scene).parent_path());
  for (const char* name : kSimulateOutputs) guard.check(out / name);
  return description;
}

/// The scene's projector placement (or the default one) with --brightness and
/// --projector-rotation applied.
sim::ProjectorPlacement projector_placement(const SimulateArgs& a,
                                            const sim::SceneDescription& description) {
  sim::ProjectorPlacement placement = description.projector.value_or(sim::ProjectorPlacement{});
  if (!description.projector || a.brightness != 1)
    placement.intensity = sim::ProjectorPlacement::level_intensity(a.brightness);
  placement.rotation_deg += a.projector_rotation;
  return placement;
}

/// The calibration handed to reconstruction: the rendered rig with the --perturb-* errors.
camera::StereoRig handed_calibration(const SimulateArgs& a, const camera::StereoRig& rig) {
  sim::CalibrationPerturbation perturbation = a.perturbation;
  perturbation.rotation_rad = a.perturb_rotation_deg * std::numbers::pi / 180.0;
  perturbation.seed = a.render.seed + 1000;
  return sim::perturb_calibration(rig, perturbation);
}

nlohmann::json simulation_json(const SimulateArgs& a, const camera::StereoRig& rig,
                               const camera::StereoRig& handed, const cv::Mat& pattern,
                               const sim::ProjectorPlacement& placement,
                               const sim::StereoFrame& frame) {
  const sim::GroundTruthSummary truth = sim::summarize_ground_truth(frame);
  return {
      {"scene", a.scene},
      {"distance_mm", a.procedural.distance_mm},
      {"image_size", {rig.left.width(), rig.left.height()}},
      {"samples_per_pixel", a.render.samples_per_pixel},
      {"projector",
       {{"enabled", !a.no_projector},
        {"pattern_size", {pattern.cols, pattern.rows}},
        {"intensity", placement.intensity},
        {"rotation_deg", placement.rotation_deg},
        {"position_mm",
         {placement.position_mm.x(), placement.position_mm.y(), placement.position_mm.z()}}}},
      {"ground_truth",
       {{"disparity_valid_fraction", truth.disparity_valid_fraction()},
        {"disparity_min_px", truth.disparity_min_px},
        {"disparity_max_px", truth.disparity_max_px},
        {"pattern_cells_visible_left", truth.cells_visible_left},
        {"pattern_cells_visible_left_percent", 100.0 *
                                                   static_cast<double>(truth.cells_visible_left) /
                                                   static_cast<double>(pattern.total())}}},
      {"render",
       {{"camera_rays", frame.summary.camera_rays},
        {"shadow_rays", frame.summary.shadow_rays},
        {"truth_rays", frame.summary.truth_rays},
        {"dead_pixels", frame.summary.dead_pixels},
        {"seconds", frame.summary.seconds},
        {"rays_per_second", frame.summary.rays_per_second()}}},
      {"calibration_perturbed", !handed.T_right_left.isApprox(rig.T_right_left, 0.0) ||
                                    handed.left.intrinsics().fx != rig.left.intrinsics().fx},
  };
}

void print_simulation(const nlohmann::json& r, std::size_t files, const std::string& out) {
  const nlohmann::json& truth = r["ground_truth"];
  std::printf("Rendered %s at %g mm: %dx%d px, %d rays/px, %.1f ms (%.2f Mrays/s)\n",
              r["scene"].get<std::string>().c_str(), r["distance_mm"].get<double>(),
              r["image_size"][0].get<int>(), r["image_size"][1].get<int>(),
              r["samples_per_pixel"].get<int>(), 1e3 * r["render"]["seconds"].get<double>(),
              r["render"]["rays_per_second"].get<double>() / 1e6);
  std::printf(
      "Ground truth: disparity %.2f..%.2f px on %.1f%% of the rectified grid; %zu pattern cells "
      "visible (%.1f%%)\n",
      truth["disparity_min_px"].get<double>(), truth["disparity_max_px"].get<double>(),
      100.0 * truth["disparity_valid_fraction"].get<double>(),
      truth["pattern_cells_visible_left"].get<std::size_t>(),
      truth["pattern_cells_visible_left_percent"].get<double>());
  std::printf("Wrote %zu files to %s\n", files, out.c_str());
}

void run_simulate(const Context& context, const SimulateArgs& a) {
  namespace fs = std::filesystem;
  const fs::path calibration =
      a.calibration.empty() ? data_file("calibration/naneye_stereo.yaml") : fs::path(a.calibration);
  const fs::path out(a.output);
  check_argument(a.pattern.empty() || a.pattern_size == 0,
                 "--pattern and --pattern-size exclude each other");
  // Default: the embedded 125x125 / 7x7 / d = 8 pattern of the pattern component.
  const fs::path pattern_path = !a.pattern.empty()    ? fs::path(a.pattern)
                                : a.pattern_size == 0 ? data_file("pattern/pattern_125_7_8.png")
                                                      : fs::path();
  OutputGuard guard;
  guard.read(calibration);
  guard.read(pattern_path);
  if (!sim::parse_scene_kind(a.scene)) guard.read(a.scene);
  for (const char* name : kSimulateOutputs) guard.check(out / name);
  check_argument(a.brightness == 1 || a.brightness == 2, "--brightness must be 1 or 2, got ",
                 a.brightness);
  check_argument(a.pattern_size == 0 || (a.pattern_size >= 2 && a.pattern_size <= 4096),
                 "--pattern-size must be in [2, 4096], got ", a.pattern_size);
  check_argument(a.resolution == 0 || (a.resolution >= 8 && a.resolution <= kMaxRenderSide),
                 "--resolution must be 0 (calibration size) or in [8, ", kMaxRenderSide, "], got ",
                 a.resolution);
  require_valid(a.render, {{"samples_per_pixel", "--samples"},
                           {"lens.aperture_mm", "--aperture"},
                           {"lens.focus_distance_mm", "--focus"},
                           {"sensor.noise_sigma", "--noise"},
                           {"sensor.gamma", "--gamma"},
                           {"sensor.bit_depth", "--bits"},
                           {"threads", "--threads"}});

  const camera::StereoRig rig = render_rig(a, calibration);
  const sim::SceneDescription description = scene_description(a, guard, out);
  const sim::ProjectorPlacement placement = projector_placement(a, description);
  const cv::Mat pattern = pattern_path.empty() ? sim::random_binary_pattern(
                                                     a.pattern_size, a.pattern_size, a.render.seed)
                                               : load_pattern(pattern_path);
  const sim::Projector projector = sim::Projector::with_camera_lens(rig.left, pattern, placement);
  const auto progress = progress_bar(context);
  report_progress(progress, 0, 3, "simulate");
  const sim::StereoFrame frame =
      sim::StereoRenderer(rig, a.render)
          .render(description.scene, a.no_projector ? nullptr : &projector,
                  [&](std::size_t done, std::size_t total, std::string_view) {
                    report_progress(progress, done, total, "simulate");
                  });
  const camera::StereoRig handed = handed_calibration(a, rig);
  // One set: simulation.json moved in last; files of a previous run not written now removed.
  OutputSet set(out, "simulate", "simulation.json");
  std::vector<fs::path> files;  // final paths, in the order written
  for (const fs::path& f : sim::write_stereo_frame(set.staging_folder(), frame, rig, handed,
                                                   a.no_projector ? nullptr : &projector))
    files.push_back(out / f.filename());
  nlohmann::json result = simulation_json(a, rig, handed, pattern, placement, frame);
  io::write_json(set.stage("simulation.json"), result);
  set.commit(guard);
  files.push_back(out / "simulation.json");
  nlohmann::json listed = nlohmann::json::array();
  for (const auto& f : files) listed.push_back(f.string());
  result["outputs"] = listed;
  emit(context, result, [&] { print_simulation(result, files.size(), out.string()); });
}

}  // namespace

void add_sim_commands(CLI::App& app, Context& context) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Ray-trace the micro stereo endoscope with pattern projector; images + exact ground truth");
  sim::RenderOptions& render = a->render;
  cmd->add_option("--scene", a->scene, "plane|tilted|sphere|tissue|tooth or a scene JSON file");
  cmd->add_option("--distance", a->procedural.distance_mm,
                  "Working distance of a built-in scene, mm")
      ->check(positive(1e5));
  cmd->add_option("--tilt", a->procedural.tilt_deg, "Tilt of the 'tilted' plane, degrees")
      ->check(in_range(-90, 90));
  cmd->add_option("--pattern", a->pattern,
                  "Pattern image, one pixel per cell (default: the embedded 125x125, 7x7 words, "
                  "d = 8 pattern)");
  cmd->add_option("--pattern-size", a->pattern_size,
                  "Use a random binary pattern of NxN cells instead (seeded by --seed)")
      ->check(in_range(0, 4096));
  cmd->add_option("--noise", render.sensor.noise_sigma,
                  "Gaussian sensor noise sigma on [0,1] intensities")
      ->check(in_range(0, 10));
  cmd->add_option("--brightness", a->brightness,
                  "Projector level: 1 sufficient, 2 strongly reduced");
  cmd->add_option("--projector-rotation", a->projector_rotation,
                  "Projector rotation about its axis, degrees")
      ->check(in_range(-360, 360));
  cmd->add_flag("--no-projector", a->no_projector, "Ambient light only");
  cmd->add_flag("!--no-shadows", render.shadows, "No shadow rays towards the projector");
  cmd->add_option("--seed", render.seed, "Seed of jitter, noise, pattern and perturbation")
      ->check(seed_value());
  cmd->add_option("--samples", render.samples_per_pixel,
                  "Rays per pixel (a square number, stratified)")
      ->check(in_range(1, 4096));
  cmd->add_option("--gamma", render.sensor.gamma, "Output gamma (value = radiance^(1/gamma))")
      ->check(positive(100));
  cmd->add_option("--bits", render.sensor.bit_depth, "Bit depth of the PNG images: 8 or 16");
  cmd->add_option("--aperture", render.lens.aperture_mm,
                  "Thin-lens aperture diameter in mm (0 = pinhole)")
      ->check(in_range(0, 1e3));
  cmd->add_option("--focus", render.lens.focus_distance_mm, "Focus distance of the thin lens, mm")
      ->check(positive(1e5));
  cmd->add_option("--resolution", a->resolution,
                  "Render at NxN pixels with the same lens (0 = calibration size)")
      ->check(in_range(0, kMaxRenderSide));
  cmd->add_option("--threads", render.threads, "Render threads (0 = all cores)")
      ->check(in_range(0, 1024));
  cmd->add_option("--calibration", a->calibration,
                  "Stereo calibration, OpenCV YAML (default: embedded NanEye rig)");
  cmd->add_option("--perturb-focal", a->perturbation.focal_px,
                  "Std of fx, fy in the handed-out calibration, px")
      ->check(in_range(0, 1e3));
  cmd->add_option("--perturb-principal", a->perturbation.principal_px, "Std of cx, cy, px")
      ->check(in_range(0, 1e3));
  cmd->add_option("--perturb-distortion", a->perturbation.distortion,
                  "Std of each distortion coefficient")
      ->check(in_range(0, 10));
  cmd->add_option("--perturb-rotation", a->perturb_rotation_deg,
                  "Std of each extrinsic rotation component, degrees")
      ->check(in_range(0, 180));
  cmd->add_option("--perturb-translation", a->perturbation.translation_mm,
                  "Std of each extrinsic translation component, mm")
      ->check(in_range(0, 1e3));
  cmd->add_option("-o,--output", a->output, "Output folder")->required();
  add_json_flag(*cmd, context);
  cmd->callback([&context, a] { run_simulate(context, *a); });
}

}  // namespace onlinesurg::cli

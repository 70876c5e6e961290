#include "onlinesurg/sim/renderer.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string_view>
#include <thread>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/parallel.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::sim {
namespace {

constexpr double kShadowEpsilon = 1e-4;  // mm: start and end offset of shadow rays
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

int strata(int samples) {
  return static_cast<int>(std::lround(std::sqrt(static_cast<double>(samples))));
}

/// A stream of random numbers per (seed, purpose, camera, row), independent of the thread layout.
Random row_random(std::uint64_t seed, std::uint64_t purpose, int camera, int row) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ULL;
  h ^= (purpose + 1) * 0xBF58476D1CE4E5B9ULL;
  h ^= (static_cast<std::uint64_t>(camera) + 1) * 0x94D049BB133111EBULL;
  h ^= (static_cast<std::uint64_t>(row) + 7) * 0xD6E8FEB86659FD93ULL;
  return Random(h);
}

/// Shirley's concentric map of the unit square onto the unit disc.
Eigen::Vector2d concentric_disc(double u, double v) {
  const double a = 2.0 * u - 1.0;
  const double b = 2.0 * v - 1.0;
  if (a == 0.0 && b == 0.0) return Eigen::Vector2d::Zero();
  double r;
  double phi;
  if (a * a > b * b) {
    r = a;
    phi = (std::numbers::pi / 4.0) * (b / a);
  } else {
    r = b;
    phi = std::numbers::pi / 2.0 - (std::numbers::pi / 4.0) * (a / b);
  }
  return {r * std::cos(phi), r * std::sin(phi)};
}

/// The light a hit point receives (see the header for the model), split so the shadow rays of a
/// whole row can be traced as one batch: `ambient` always counts, `direct` only when the shadow
/// ray (hit point → light, up to `distance`) is free.
struct LightPath {
  double ambient = 0.0;
  bool candidate = false;  ///< in the pattern and facing the light: lit unless shadowed
  double direct = 0.0;
  PatternSample sample;
  Eigen::Vector3d to_light = Eigen::Vector3d::Zero();  ///< unit
  double distance = 0.0;
};

/// x^n for the Phong lobe; whole exponents (the usual case) by repeated squaring, which is several
/// times faster than std::pow and exact to a few ulp.
double phong_power(double x, double n) {
  if (n >= 1.0 && n <= 1024.0 && n == std::floor(n)) {
    auto e = static_cast<unsigned>(n);
    double result = 1.0;
    while (e != 0U) {
      if ((e & 1U) != 0U) result *= x;
      x *= x;
      e >>= 1U;
    }
    return result;
  }
  return std::pow(x, n);
}

LightPath light_path(const Scene& scene, const Projector* projector, const Hit& hit,
                     const Eigen::Vector3d& direction, bool need_cell) {
  LightPath out;
  const Material& m = scene.material(hit.object);
  const double albedo = m.albedo_at(hit.point);
  out.ambient = albedo * scene.ambient();
  if (projector == nullptr) return out;
  const std::optional<PatternSample> s = projector->sample(hit.point);  // pseudo-code of Sec. 3.3.3
  if (!s || (s->attenuation <= 0.0 && !need_cell)) return out;
  const Eigen::Vector3d to_light = projector->position() - hit.point;
  const double dist = to_light.norm();
  if (!(dist > 2.0 * kShadowEpsilon)) return out;
  const Eigen::Vector3d l = to_light / dist;
  const double cosine = hit.normal.dot(l);
  if (!(cosine > 0.0)) return out;
  out.candidate = true;
  out.sample = *s;
  out.to_light = l;
  out.distance = dist;
  const double irradiance = projector->placement().intensity / (dist * dist) * s->attenuation;
  out.direct = albedo * irradiance * cosine;
  if (m.specular > 0.0) {
    const Eigen::Vector3d reflected = 2.0 * cosine * hit.normal - l;
    const double rv = -reflected.dot(direction);
    if (rv > 0.0) out.direct += m.specular * irradiance * phong_power(rv, m.shininess);
  }
  return out;
}

/// Per-thread scratch buffers of one image row (allocated once per thread and reused).
struct RowBuffers {
  std::vector<Eigen::Vector3d> origins, directions;
  std::vector<std::optional<Hit>> hits;
  std::vector<LightPath> paths;
  std::vector<Eigen::Vector3d> shadow_origins, shadow_directions;
  std::vector<double> shadow_t;
  std::vector<std::uint8_t> blocked;
  std::vector<std::size_t> shadow_of;  ///< which path each shadow ray belongs to

  /// Traces the shadow rays of `paths` (candidates only); clears `candidate` where blocked.
  std::size_t resolve_shadows(const Scene& scene, bool shadows) {
    if (!shadows) return 0;
    shadow_origins.clear();
    shadow_directions.clear();
    shadow_t.clear();
    shadow_of.clear();
    for (std::size_t i = 0; i < paths.size(); ++i) {
      if (!paths[i].candidate) continue;
      shadow_origins.push_back(hits[i]->point);
      shadow_directions.push_back(paths[i].to_light);
      shadow_t.push_back(paths[i].distance - kShadowEpsilon);
      shadow_of.push_back(i);
    }
    blocked.resize(shadow_of.size());
    scene.occluded_batch(shadow_origins, shadow_directions, kShadowEpsilon, shadow_t, blocked);
    for (std::size_t k = 0; k < shadow_of.size(); ++k) {
      if (blocked[k] != 0) paths[shadow_of[k]].candidate = false;
    }
    return shadow_of.size();
  }
};

/// One view's rendering job: the scene, the camera's ray table and pose, the outputs.
struct ViewJob {
  const Scene& scene;
  const Projector* projector;
  const RenderOptions& options;
  const StereoRenderer::RayTable& table;
  int camera;                     ///< 0 left, 1 right (selects the noise stream)
  Eigen::Matrix3d R;              ///< rotation of T_world_cam (world = left camera)
  Eigen::Vector3d C;              ///< camera centre in the world
  Eigen::Isometry3d T_cam_world;  ///< world → this camera
  ViewImages& view;
};

/// Allocates the images of one view, h × w.
void create_view_images(ViewImages& view, int h, int w, int bit_depth) {
  view.radiance.create(h, w, CV_32FC1);
  view.depth.create(h, w, CV_32FC1);
  view.cells.create(h, w, CV_32SC1);
  view.pattern_coords.create(h, w, CV_32FC2);
  view.image.create(h, w, bit_depth == 8 ? CV_8UC1 : CV_16UC1);
}

/// The sensor model of one pixel: clamp, gamma, Gaussian noise, quantisation to the bit depth.
void write_sensor_value(const SensorOptions& sensor, double radiance, Random& noise, cv::Mat& image,
                        int row, int col) {
  const double max_value = sensor.bit_depth == 8 ? 255.0 : 65535.0;
  double v = std::clamp(radiance, 0.0, 1.0);
  if (sensor.gamma != 1.0) v = std::pow(v, 1.0 / sensor.gamma);
  if (sensor.noise_sigma > 0.0) v += noise.normal(0.0, sensor.noise_sigma);
  v = std::clamp(v, 0.0, 1.0) * max_value + 0.5;
  if (sensor.bit_depth == 8) {
    image.at<std::uint8_t>(row, col) = static_cast<std::uint8_t>(v);
  } else {
    image.at<std::uint16_t>(row, col) = static_cast<std::uint16_t>(v);
  }
}

/// Phase 1 of a row: the supersampled radiance, all rays of the row in one batch, then their
/// shadow rays, then the sensor model. Returns the shadow rays traced.
std::size_t render_radiance_row(const ViewJob& job, int row, RowBuffers& buf) {
  const int w = job.view.radiance.cols;
  const int S = job.options.samples_per_pixel;
  Random noise = row_random(job.options.seed, 1, job.camera, row);
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(S);
  const std::size_t row_base = static_cast<std::size_t>(row) * n;
  buf.origins.resize(n);
  buf.directions.resize(n);
  buf.hits.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector3f& d = job.table.direction[row_base + j];
    buf.directions[j] = job.R * d.cast<double>();
    buf.origins[j] = job.C + job.R * job.table.origin[row_base + j].cast<double>();
  }
  job.scene.intersect_batch(buf.origins, buf.directions, 0.0, buf.hits);
  buf.paths.assign(n, LightPath{});
  for (std::size_t j = 0; j < n; ++j) {
    if (buf.hits[j])
      buf.paths[j] = light_path(job.scene, job.projector, *buf.hits[j], buf.directions[j], false);
  }
  const std::size_t shadow_rays = buf.resolve_shadows(job.scene, job.options.shadows);
  for (int col = 0; col < w; ++col) {
    double sum = 0.0;
    for (int k = 0; k < S; ++k) {
      const LightPath& p = buf.paths[static_cast<std::size_t>(col) * static_cast<std::size_t>(S) +
                                     static_cast<std::size_t>(k)];
      sum += p.ambient + (p.candidate ? p.direct : 0.0);
    }
    const double radiance = sum / S;
    job.view.radiance.at<float>(row, col) = static_cast<float>(radiance);
    write_sensor_value(job.options.sensor, radiance, noise, job.view.image, row, col);
  }
  return shadow_rays;
}

/// Phase 2 of a row: the ground truth (depth, pattern cell and coordinates) through the pixel
/// centres, pinhole rays without aperture. Returns the shadow rays traced.
std::size_t render_truth_row(const ViewJob& job, int row, RowBuffers& buf) {
  const int w = job.view.depth.cols;
  const std::size_t W = static_cast<std::size_t>(w);
  buf.origins.assign(W, job.C);
  buf.directions.resize(W);
  buf.hits.resize(W);
  for (std::size_t col = 0; col < W; ++col)
    buf.directions[col] = job.R * job.table.centre[static_cast<std::size_t>(row) * W + col];
  job.scene.intersect_batch(buf.origins, buf.directions, 0.0, buf.hits);
  buf.paths.assign(W, LightPath{});
  for (std::size_t col = 0; col < W; ++col) {
    if (buf.hits[col])
      buf.paths[col] =
          light_path(job.scene, job.projector, *buf.hits[col], buf.directions[col], true);
  }
  const std::size_t shadow_rays = buf.resolve_shadows(job.scene, job.options.shadows);
  for (int col = 0; col < w; ++col) {
    const std::optional<Hit>& hit = buf.hits[static_cast<std::size_t>(col)];
    const LightPath& p = buf.paths[static_cast<std::size_t>(col)];
    job.view.depth.at<float>(row, col) =
        hit ? static_cast<float>((job.T_cam_world * hit->point).z()) : kNaNf;
    job.view.cells.at<int>(row, col) =
        p.candidate ? p.sample.row * job.projector->pattern().cols + p.sample.col : -1;
    job.view.pattern_coords.at<cv::Vec2f>(row, col) =
        p.candidate ? cv::Vec2f(static_cast<float>(p.sample.pixel.x()),
                                static_cast<float>(p.sample.pixel.y()))
                    : cv::Vec2f(kNaNf, kNaNf);
  }
  return shadow_rays;
}

/// Phase 3 of a row: the ground-truth disparity on the rectified left grid and the visibility of
/// each point in the right camera (inside its image and a free line of sight to its centre).
/// Returns the visibility rays traced.
std::size_t render_disparity_row(const Scene& scene, const camera::StereoRig& rig,
                                 const Rectification& rect, int row, RowBuffers& buf,
                                 StereoFrame& frame) {
  const std::size_t W = static_cast<std::size_t>(frame.disparity.cols);
  const Eigen::Matrix3d R_left_rect = rect.R_rect_left.transpose();
  const Eigen::Vector3d C_right = rig.T_right_left.inverse().translation();
  buf.origins.assign(W, Eigen::Vector3d::Zero());
  buf.directions.resize(W);
  buf.hits.resize(W);
  for (std::size_t col = 0; col < W; ++col) {
    const Eigen::Vector3d ray_rect((static_cast<double>(col) - rect.cx) / rect.focal_px,
                                   (row - rect.cy) / rect.focal_px, 1.0);
    buf.directions[col] = (R_left_rect * ray_rect).normalized();
  }
  scene.intersect_batch(buf.origins, buf.directions, 0.0, buf.hits);
  buf.shadow_origins.clear();
  buf.shadow_directions.clear();
  buf.shadow_t.clear();
  buf.shadow_of.clear();
  for (std::size_t col = 0; col < W; ++col) {
    const std::optional<Hit>& hit = buf.hits[col];
    frame.disparity.at<float>(row, static_cast<int>(col)) =
        hit ? static_cast<float>(rect.disparity(hit->point)) : kNaNf;
    frame.visible_right.at<std::uint8_t>(row, static_cast<int>(col)) = 0;
    if (!hit) continue;
    const std::optional<Eigen::Vector2d> px = rig.right.project(rig.T_right_left * hit->point);
    if (!px || !rig.right.contains(*px)) continue;
    const Eigen::Vector3d to_right = C_right - hit->point;
    const double dist = to_right.norm();
    buf.shadow_origins.push_back(hit->point);
    buf.shadow_directions.push_back(to_right / dist);
    buf.shadow_t.push_back(dist - kShadowEpsilon);
    buf.shadow_of.push_back(col);
  }
  buf.blocked.resize(buf.shadow_of.size());
  scene.occluded_batch(buf.shadow_origins, buf.shadow_directions, kShadowEpsilon, buf.shadow_t,
                       buf.blocked);
  for (std::size_t k = 0; k < buf.shadow_of.size(); ++k) {
    if (buf.blocked[k] == 0)
      frame.visible_right.at<std::uint8_t>(row, static_cast<int>(buf.shadow_of[k])) = 255;
  }
  return buf.shadow_of.size();
}

}  // namespace

bool RenderOptions::is_valid(std::string* why) const {
  const int n = strata(samples_per_pixel);
  if (samples_per_pixel < 1 || samples_per_pixel > 256 || n * n != samples_per_pixel) {
    return invalid(why,
                   detail::concat("samples_per_pixel must be a square number in [1, 256], got ",
                                  samples_per_pixel));
  }
  if (!(lens.aperture_mm >= 0.0 && lens.aperture_mm <= 1.0)) {
    return invalid(why,
                   detail::concat("lens.aperture_mm must be in [0, 1], got ", lens.aperture_mm));
  }
  if (!(lens.focus_distance_mm > 0.0 && std::isfinite(lens.focus_distance_mm))) {
    return invalid(
        why, detail::concat("lens.focus_distance_mm must be > 0, got ", lens.focus_distance_mm));
  }
  if (!(sensor.noise_sigma >= 0.0 && sensor.noise_sigma <= 1.0)) {
    return invalid(
        why, detail::concat("sensor.noise_sigma must be in [0, 1], got ", sensor.noise_sigma));
  }
  if (!(sensor.gamma > 0.0 && std::isfinite(sensor.gamma))) {
    return invalid(why, detail::concat("sensor.gamma must be > 0, got ", sensor.gamma));
  }
  if (sensor.bit_depth != 8 && sensor.bit_depth != 16) {
    return invalid(why, detail::concat("sensor.bit_depth must be 8 or 16, got ", sensor.bit_depth));
  }
  if (threads < 0 || threads > 256)
    return invalid(why, detail::concat("threads must be in [0, 256], got ", threads));
  return true;
}

StereoRenderer::StereoRenderer(const camera::StereoRig& rig, const RenderOptions& options)
    : rig_(rig), options_(options) {
  check_options(options, "RenderOptions");
  check_argument(rig.left.width() == rig.right.width() && rig.left.height() == rig.right.height(),
                 "StereoRenderer: both cameras must have the same image size");
  check_argument(rig.T_right_left.matrix().allFinite(),
                 "StereoRenderer: T_right_left must be finite");
  rectification_ = rectification(rig);
  const int w = rig.left.width();
  const int h = rig.left.height();
  const int n = strata(options.samples_per_pixel);
  const int S = options.samples_per_pixel;
  const std::size_t pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  // Stratified sub-pixel offsets (shared by both cameras) and thin-lens disc samples.
  offsets_.resize(pixels * static_cast<std::size_t>(S));
  std::vector<Eigen::Vector2d> lens_points(offsets_.size(), Eigen::Vector2d::Zero());
  for (int row = 0; row < h; ++row) {
    Random jitter = row_random(options.seed, 0, 0, row);
    for (int col = 0; col < w; ++col) {
      const std::size_t base = (static_cast<std::size_t>(row) * static_cast<std::size_t>(w) +
                                static_cast<std::size_t>(col)) *
                               static_cast<std::size_t>(S);
      std::vector<int> permutation(static_cast<std::size_t>(S));
      for (int k = 0; k < S; ++k) permutation[static_cast<std::size_t>(k)] = k;
      for (int k = S - 1; k > 0; --k) {
        std::swap(
            permutation[static_cast<std::size_t>(k)],
            permutation[static_cast<std::size_t>(jitter.index(static_cast<std::uint64_t>(k) + 1))]);
      }
      for (int k = 0; k < S; ++k) {
        const int sx = k % n;
        const int sy = k / n;
        const double jx = options.jitter ? jitter.uniform() : 0.5;
        const double jy = options.jitter ? jitter.uniform() : 0.5;
        offsets_[base + static_cast<std::size_t>(k)] = Eigen::Vector2f(
            static_cast<float>((sx + jx) / n - 0.5), static_cast<float>((sy + jy) / n - 0.5));
        // The lens disc is stratified too, with strata decorrelated from the pixel strata.
        const int p = permutation[static_cast<std::size_t>(k)];
        const double lx = options.jitter ? jitter.uniform() : 0.5;
        const double ly = options.jitter ? jitter.uniform() : 0.5;
        lens_points[base + static_cast<std::size_t>(k)] =
            concentric_disc(((p % n) + lx) / n, ((p / n) + ly) / n);
      }
    }
  }
  std::vector<Eigen::Vector2d> sample_px(offsets_.size());
  std::vector<Eigen::Vector2d> centre_px(pixels);
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const std::size_t pix = static_cast<std::size_t>(row) * static_cast<std::size_t>(w) +
                              static_cast<std::size_t>(col);
      centre_px[pix] = Eigen::Vector2d(col, row);
      for (int k = 0; k < S; ++k) {
        const std::size_t i = pix * static_cast<std::size_t>(S) + static_cast<std::size_t>(k);
        sample_px[i] = Eigen::Vector2d(col + offsets_[i].x(), row + offsets_[i].y());
      }
    }
  }
  const double radius = options.lens.aperture_mm / 2.0;
  for (int c = 0; c < 2; ++c) {
    const camera::PinholeCamera& cam = c == 0 ? rig.left : rig.right;
    RayTable& table = tables_[c];
    table.centre = cam.rays(centre_px);
    const std::vector<Eigen::Vector3d> dirs = cam.rays(sample_px);
    table.origin.assign(dirs.size(), Eigen::Vector3f::Zero());
    table.direction.resize(dirs.size());
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      if (!dirs[i].allFinite() || radius == 0.0) {
        table.direction[i] = dirs[i].cast<float>();
        continue;
      }
      // Thin lens: every ray through the lens point meets the pinhole ray on the focal plane.
      const Eigen::Vector3d focal_point = dirs[i] * (options.lens.focus_distance_mm / dirs[i].z());
      const Eigen::Vector3d origin(radius * lens_points[i].x(), radius * lens_points[i].y(), 0.0);
      table.origin[i] = origin.cast<float>();
      table.direction[i] = (focal_point - origin).normalized().cast<float>();
    }
    for (const auto& d : table.centre) table.dead_pixels += d.allFinite() ? 0 : 1;
  }
}

std::vector<Eigen::Vector3d> StereoRenderer::sample_directions(int camera, int col, int row) const {
  check_argument(camera == 0 || camera == 1, "sample_directions: camera must be 0 or 1");
  check_argument(col >= 0 && row >= 0 && col < rig_.left.width() && row < rig_.left.height(),
                 "sample_directions: pixel outside the image");
  const std::size_t S = static_cast<std::size_t>(options_.samples_per_pixel);
  const std::size_t base =
      (static_cast<std::size_t>(row) * static_cast<std::size_t>(rig_.left.width()) +
       static_cast<std::size_t>(col)) *
      S;
  std::vector<Eigen::Vector3d> out;
  for (std::size_t k = 0; k < S; ++k)
    out.push_back(tables_[camera].direction[base + k].cast<double>());
  return out;
}

std::vector<Eigen::Vector2d> StereoRenderer::sample_pixels(int col, int row) const {
  check_argument(col >= 0 && row >= 0 && col < rig_.left.width() && row < rig_.left.height(),
                 "sample_pixels: pixel outside the image");
  const std::size_t S = static_cast<std::size_t>(options_.samples_per_pixel);
  const std::size_t base =
      (static_cast<std::size_t>(row) * static_cast<std::size_t>(rig_.left.width()) +
       static_cast<std::size_t>(col)) *
      S;
  std::vector<Eigen::Vector2d> out;
  for (std::size_t k = 0; k < S; ++k)
    out.emplace_back(col + offsets_[base + k].x(), row + offsets_[base + k].y());
  return out;
}

StereoFrame StereoRenderer::render(const Scene& scene, const Projector* projector,
                                   const ProgressCallback& progress) const {
  check_argument(scene.committed(), "StereoRenderer::render: commit() the scene first");
  const Stopwatch watch;
  const Eigen::Isometry3d T_left_right = rig_.T_right_left.inverse();
  scene.check_viewpoint(Eigen::Vector3d::Zero(), "the left camera");
  scene.check_viewpoint(T_left_right.translation(), "the right camera");
  if (projector != nullptr) scene.check_viewpoint(projector->position(), "the projector");

  const int w = rig_.left.width();
  const int h = rig_.left.height();
  const std::size_t rows = static_cast<std::size_t>(h);
  const std::size_t pixels = static_cast<std::size_t>(w) * rows;
  const int threads = resolve_thread_count(options_.threads);
  StereoFrame frame;
  frame.rectification = rectification_;
  // Each row writes only its own pixels and draws noise from its own stream (row_random), and the
  // ray counts are sums: the frame is the same for every thread count.
  std::vector<ViewJob> jobs;
  jobs.reserve(2);
  for (int c = 0; c < 2; ++c) {
    // World (= left camera) pose of this camera.
    const Eigen::Isometry3d T_world_cam = c == 0 ? Eigen::Isometry3d::Identity() : T_left_right;
    jobs.push_back({.scene = scene,
                    .projector = projector,
                    .options = options_,
                    .table = tables_[c],
                    .camera = c,
                    .R = T_world_cam.linear(),
                    .C = T_world_cam.translation(),
                    .T_cam_world = T_world_cam.inverse(),
                    .view = c == 0 ? frame.left : frame.right});
    create_view_images(jobs.back().view, h, w, options_.sensor.bit_depth);
    frame.summary.camera_rays += pixels * static_cast<std::size_t>(options_.samples_per_pixel);
    frame.summary.truth_rays += pixels;
    frame.summary.dead_pixels += tables_[c].dead_pixels;
  }
  frame.disparity.create(h, w, CV_32FC1);
  frame.visible_right.create(h, w, CV_8UC1);
  // One parallel loop a frame over the rows of the three phases (left view, right view, ground
  // truth), which do not depend on each other. Progress is reported by the caller's thread only
  // (a ProgressCallback need not be thread-safe).
  static constexpr std::array<std::string_view, 3> kStages = {"left view", "right view",
                                                              "ground truth"};
  std::atomic<std::size_t> shadow_rays{0}, done{0};
  const std::thread::id caller = std::this_thread::get_id();
  parallel_for(0, 3 * rows, threads, [&](std::size_t task) {
    thread_local RowBuffers buf;
    const std::size_t phase = task / rows;
    const int r = static_cast<int>(task % rows);
    shadow_rays +=
        phase < 2 ? render_radiance_row(jobs[phase], r, buf) + render_truth_row(jobs[phase], r, buf)
                  : render_disparity_row(scene, rig_, rectification_, r, buf, frame);
    const std::size_t finished = ++done;
    if (std::this_thread::get_id() == caller)
      report_progress(progress, finished, 3 * rows, kStages[phase]);
  });
  frame.summary.truth_rays += pixels;
  frame.summary.shadow_rays = shadow_rays.load();
  frame.summary.seconds = watch.seconds();
  report_progress(progress, 3 * rows, 3 * rows, "ground truth");
  return frame;
}

}  // namespace onlinesurg::sim

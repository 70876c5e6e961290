#include "onlinesurg/sim/renderer.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <thread>

#include "onlinesurg/core/error.hpp"
#include "random.hpp"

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

/// Runs body(row) for rows [0, rows) on `threads` threads (rows handed out one by one).
template <typename Body>
void parallel_rows(int rows, int threads, const Body& body) {
  std::atomic<int> next{0};
  const auto worker = [&] {
    for (int row = next.fetch_add(1); row < rows; row = next.fetch_add(1)) body(row);
  };
  if (threads <= 1) {
    worker();
    return;
  }
  std::vector<std::jthread> pool;
  pool.reserve(static_cast<std::size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
}

/// Inverts the lens for a list of pixels: unit camera-frame rays, NaN where the inversion fails.
std::vector<Eigen::Vector3d> invert_lens(const camera::PinholeCamera& cam,
                                         const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<Eigen::Vector2d> xd(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) xd[i] = cam.pixel_to_distorted(pixels[i]);
  std::vector<Eigen::Vector2d> xn(pixels.size());
  camera::undistort_points(cam.distortion(), xd, xn);  // (A.4)
  std::vector<Eigen::Vector3d> rays(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const bool ok =
        xn[i].allFinite() && (camera::distort(cam.distortion(), xn[i]) - xd[i]).norm() <= 1e-9;
    rays[i] = ok ? Eigen::Vector3d(xn[i].x(), xn[i].y(), 1.0).normalized()
                 : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return rays;
}

struct Shading {
  double radiance = 0.0;
  bool lit = false;  ///< light from the projector reaches the point (any cell, black ones too)
  PatternSample sample;
  std::size_t shadow_rays = 0;
};

/// Radiance of a hit seen along `direction` (see the header for the model).
Shading shade(const Scene& scene, const Projector* projector, const Hit& hit,
              const Eigen::Vector3d& direction, bool shadows, bool need_cell) {
  Shading out;
  const Material& m = scene.material(hit.object);
  out.radiance = m.albedo * scene.ambient();
  if (projector == nullptr) return out;
  const std::optional<PatternSample> s = projector->sample(hit.point);
  if (!s || (s->attenuation <= 0.0 && !need_cell)) return out;
  const Eigen::Vector3d to_light = projector->position() - hit.point;
  const double dist = to_light.norm();
  if (!(dist > 2.0 * kShadowEpsilon)) return out;
  const Eigen::Vector3d l = to_light / dist;
  const double cosine = hit.normal.dot(l);
  if (!(cosine > 0.0)) return out;
  if (shadows) {
    ++out.shadow_rays;
    if (scene.occluded(hit.point, l, kShadowEpsilon, dist - kShadowEpsilon)) return out;
  }
  out.lit = true;
  out.sample = *s;
  const double irradiance = projector->placement().intensity / (dist * dist) * s->attenuation;
  out.radiance += m.albedo * irradiance * cosine;
  if (m.specular > 0.0) {
    const Eigen::Vector3d reflected = 2.0 * cosine * hit.normal - l;
    const double rv = -reflected.dot(direction);
    if (rv > 0.0) out.radiance += m.specular * irradiance * std::pow(rv, m.shininess);
  }
  return out;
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
    table.centre = invert_lens(cam, centre_px);
    const std::vector<Eigen::Vector3d> dirs = invert_lens(cam, sample_px);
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
  const int S = options_.samples_per_pixel;
  const int threads = options_.threads > 0
                          ? options_.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const bool shadows = options_.shadows;
  StereoFrame frame;
  frame.rectification = rectification_;
  std::atomic<std::size_t> shadow_rays{0};

  for (int c = 0; c < 2; ++c) {
    ViewImages& view = c == 0 ? frame.left : frame.right;
    const RayTable& table = tables_[c];
    // World (= left camera) pose of this camera.
    const Eigen::Isometry3d T_world_cam = c == 0 ? Eigen::Isometry3d::Identity() : T_left_right;
    const Eigen::Matrix3d R = T_world_cam.linear();
    const Eigen::Vector3d C = T_world_cam.translation();
    const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
    view.radiance.create(h, w, CV_32FC1);
    view.depth.create(h, w, CV_32FC1);
    view.cells.create(h, w, CV_32SC1);
    view.pattern_coords.create(h, w, CV_32FC2);
    view.image.create(h, w, options_.sensor.bit_depth == 8 ? CV_8UC1 : CV_16UC1);
    const double max_value = options_.sensor.bit_depth == 8 ? 255.0 : 65535.0;
    parallel_rows(h, threads, [&](int row) {
      std::size_t local_shadow = 0;
      Random noise = row_random(options_.seed, 1, c, row);
      for (int col = 0; col < w; ++col) {
        const std::size_t pix = static_cast<std::size_t>(row) * static_cast<std::size_t>(w) +
                                static_cast<std::size_t>(col);
        // Supersampled radiance.
        double sum = 0.0;
        for (int k = 0; k < S; ++k) {
          const std::size_t i = pix * static_cast<std::size_t>(S) + static_cast<std::size_t>(k);
          const Eigen::Vector3f& d = table.direction[i];
          if (!d.allFinite()) continue;
          const Eigen::Vector3d direction = R * d.cast<double>();
          const Eigen::Vector3d origin = C + R * table.origin[i].cast<double>();
          const std::optional<Hit> hit = scene.intersect(origin, direction, 0.0);
          if (!hit) continue;
          const Shading s = shade(scene, projector, *hit, direction, shadows, false);
          sum += s.radiance;
          local_shadow += s.shadow_rays;
        }
        const double radiance = sum / S;
        view.radiance.at<float>(row, col) = static_cast<float>(radiance);
        // Sensor model.
        double v = std::pow(std::clamp(radiance, 0.0, 1.0), 1.0 / options_.sensor.gamma);
        if (options_.sensor.noise_sigma > 0.0) v += noise.normal(0.0, options_.sensor.noise_sigma);
        v = std::clamp(v, 0.0, 1.0) * max_value + 0.5;
        if (options_.sensor.bit_depth == 8) {
          view.image.at<std::uint8_t>(row, col) = static_cast<std::uint8_t>(v);
        } else {
          view.image.at<std::uint16_t>(row, col) = static_cast<std::uint16_t>(v);
        }
        // Ground truth through the pixel centre (pinhole ray, no aperture).
        float depth = kNaNf;
        int cell = -1;
        cv::Vec2f coords(kNaNf, kNaNf);
        const Eigen::Vector3d& centre = table.centre[pix];
        if (centre.allFinite()) {
          const Eigen::Vector3d direction = R * centre;
          if (const std::optional<Hit> hit = scene.intersect(C, direction, 0.0)) {
            depth = static_cast<float>((T_cam_world * hit->point).z());
            const Shading s = shade(scene, projector, *hit, direction, shadows, true);
            local_shadow += s.shadow_rays;
            if (s.lit) {
              cell = s.sample.row * (projector->pattern().cols) + s.sample.col;
              coords = cv::Vec2f(static_cast<float>(s.sample.pixel.x()),
                                 static_cast<float>(s.sample.pixel.y()));
            }
          }
        }
        view.depth.at<float>(row, col) = depth;
        view.cells.at<int>(row, col) = cell;
        view.pattern_coords.at<cv::Vec2f>(row, col) = coords;
      }
      shadow_rays += local_shadow;
    });
    frame.summary.camera_rays +=
        static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(S);
    frame.summary.truth_rays += static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    frame.summary.dead_pixels += table.dead_pixels;
    report_progress(progress, static_cast<std::size_t>(c) + 1, 3,
                    c == 0 ? "left view" : "right view");
  }

  // Ground-truth disparity on the rectified left grid.
  const Rectification& rect = rectification_;
  frame.disparity.create(h, w, CV_32FC1);
  frame.visible_right.create(h, w, CV_8UC1);
  const Eigen::Matrix3d R_left_rect = rect.R_rect_left.transpose();
  const Eigen::Vector3d C_right = T_left_right.translation();
  parallel_rows(h, threads, [&](int row) {
    std::size_t local_shadow = 0;
    for (int col = 0; col < w; ++col) {
      const Eigen::Vector3d ray_rect((col - rect.cx) / rect.focal_px,
                                     (row - rect.cy) / rect.focal_px, 1.0);
      const Eigen::Vector3d direction = (R_left_rect * ray_rect).normalized();
      float disparity = kNaNf;
      std::uint8_t visible = 0;
      if (const std::optional<Hit> hit = scene.intersect(Eigen::Vector3d::Zero(), direction, 0.0)) {
        disparity = static_cast<float>(rect.disparity(hit->point));
        const std::optional<Eigen::Vector2d> px =
            rig_.right.project(rig_.T_right_left * hit->point);
        if (px && rig_.right.contains(*px)) {
          const Eigen::Vector3d to_right = C_right - hit->point;
          const double dist = to_right.norm();
          ++local_shadow;
          if (!scene.occluded(hit->point, to_right / dist, kShadowEpsilon, dist - kShadowEpsilon))
            visible = 255;
        }
      }
      frame.disparity.at<float>(row, col) = disparity;
      frame.visible_right.at<std::uint8_t>(row, col) = visible;
    }
    shadow_rays += local_shadow;
  });
  frame.summary.truth_rays += static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  frame.summary.shadow_rays = shadow_rays.load();
  frame.summary.seconds = watch.seconds();
  report_progress(progress, 3, 3, "ground truth");
  return frame;
}

}  // namespace onlinesurg::sim

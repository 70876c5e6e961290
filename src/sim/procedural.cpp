#include "onlinesurg/sim/procedural.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::sim {

std::optional<SceneKind> parse_scene_kind(std::string_view name) {
  if (name == "plane") return SceneKind::kPlane;
  if (name == "tilted") return SceneKind::kTilted;
  if (name == "sphere") return SceneKind::kSphere;
  if (name == "tissue") return SceneKind::kTissue;
  if (name == "tooth") return SceneKind::kTooth;
  return std::nullopt;
}

const char* to_string(SceneKind kind) {
  return enum_name(kind, {"plane", "tilted", "sphere", "tissue", "tooth"});
}

bool ProceduralOptions::is_valid(std::string* why) const {
  if (!(distance_mm >= 0.5 && distance_mm <= 1000.0)) {
    return invalid(why, detail::concat("distance_mm must be in [0.5, 1000], got ", distance_mm));
  }
  if (!(tilt_deg > -80.0 && tilt_deg < 80.0))
    return invalid(why, detail::concat("tilt_deg must be in (-80, 80), got ", tilt_deg));
  if (!material.is_valid(why)) return false;
  if (!(ambient >= 0.0 && ambient <= 1.0))
    return invalid(why, detail::concat("ambient must be in [0, 1], got ", ambient));
  if (grid < 8 || grid > 2048)
    return invalid(why, detail::concat("grid must be in [8, 2048], got ", grid));
  std::string inner;
  if (!marking.is_valid(&inner)) return invalid(why, "marking: " + inner);
  return true;
}

bool SurfaceMarking::is_valid(std::string* why) const {
  if (!(std::abs(amplitude_mm) <= 100.0))
    return invalid(why, detail::concat("amplitude_mm must be within ±100, got ", amplitude_mm));
  if (!(wavelength_mm > 0.0 && wavelength_mm <= 1000.0))
    return invalid(why, detail::concat("wavelength_mm must be in (0, 1000], got ", wavelength_mm));
  if (!std::isfinite(phase_rad)) return invalid(why, "phase_rad must be finite");
  if (!(std::abs(offset_mm) <= 100.0))
    return invalid(why, detail::concat("offset_mm must be within ±100, got ", offset_mm));
  if (!(std::abs(x_min_mm) <= 100.0 && std::abs(x_max_mm) <= 100.0 && x_max_mm > x_min_mm))
    return invalid(why, "x_min_mm < x_max_mm must hold, both within ±100");
  if (!(width_mm > 0.0 && width_mm <= 10.0))
    return invalid(why, detail::concat("width_mm must be in (0, 10], got ", width_mm));
  if (!(darkness >= 0.0 && darkness < 1.0))
    return invalid(why, detail::concat("darkness must be in [0, 1), got ", darkness));
  if (!(texel_mm > 0.0 && texel_mm <= 1.0))
    return invalid(why, detail::concat("texel_mm must be in (0, 1], got ", texel_mm));
  return true;
}

double marking_y(const SurfaceMarking& m, double x_mm) {
  return m.offset_mm +
         m.amplitude_mm * std::sin(2.0 * std::numbers::pi * x_mm / m.wavelength_mm + m.phase_rad);
}

namespace {
double gauss2(double x, double y, double cx, double cy, double sigma) {
  return std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2.0 * sigma * sigma));
}
}  // namespace

double tissue_height(double x_mm, double y_mm, double distance_mm) {
  const double s = distance_mm / 10.0;  // the structure scales with the working distance
  const double x = x_mm / s;
  const double y = y_mm / s;
  // Smooth bumps of the organ surface.
  double h = 1.2 * gauss2(x, y, -3.5, -2.5, 2.5) + 0.8 * gauss2(x, y, 4.0, 3.0, 3.0) -
             0.7 * gauss2(x, y, 3.0, -4.5, 2.2) + 0.5 * std::sin(0.35 * x) * std::cos(0.3 * y);
  // A meandering vessel: a groove with a low ridge beside it (the structure to cut along).
  const double centre = 1.2 * std::sin(0.28 * x + 0.4);
  const double across = y - centre;
  h += -0.45 * std::exp(-across * across / (2.0 * 0.3 * 0.3));
  h += 0.25 * std::exp(-(across - 0.9) * (across - 0.9) / (2.0 * 0.35 * 0.35));
  return h * s;
}

double tooth_height(double x_mm, double y_mm, double distance_mm) {
  const double s = distance_mm / 10.0;
  const double x = x_mm / s;
  const double y = y_mm / s;
  // A crown: a flat-topped super-Gaussian body with two cusps and a central fissure.
  const double r2 = (x * x) / (3.2 * 3.2) + (y * y) / (2.6 * 2.6);
  double h = 2.6 * std::exp(-r2 * r2);
  h += 0.7 * gauss2(x, y, -1.3, 0.0, 0.9) + 0.6 * gauss2(x, y, 1.3, 0.2, 0.9);
  h -= 0.35 * std::exp(-x * x / (2.0 * 0.35 * 0.35)) * std::exp(-r2);
  return h * s;
}

TriangleMesh height_field_mesh(const std::function<double(double, double)>& height,
                               double distance_mm, double half_extent_mm, int grid) {
  check_argument(grid >= 2, "height_field_mesh: grid must be >= 2, got ", grid);
  check_argument(half_extent_mm > 0.0 && std::isfinite(half_extent_mm),
                 "height_field_mesh: half extent must be > 0");
  TriangleMesh mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(grid) * static_cast<std::size_t>(grid));
  const double step = 2.0 * half_extent_mm / (grid - 1);
  for (int j = 0; j < grid; ++j) {
    for (int i = 0; i < grid; ++i) {
      const double x = -half_extent_mm + i * step;
      const double y = -half_extent_mm + j * step;
      const double z = distance_mm - height(x, y);
      check_argument(std::isfinite(z), "height_field_mesh: the height is not finite at (", x, ", ",
                     y, ")");
      mesh.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                 static_cast<float>(z));
    }
  }
  for (int j = 0; j + 1 < grid; ++j) {
    for (int i = 0; i + 1 < grid; ++i) {
      const int a = j * grid + i;
      const int b = a + 1;
      const int c = a + grid;
      const int d = c + 1;
      // (b − a) × (c − a) = +x × +y = +z points away from the camera: wind the other way round.
      mesh.triangles.emplace_back(a, c, b);
      mesh.triangles.emplace_back(b, c, d);
    }
  }
  return mesh;
}

namespace {

double marking_slope(const SurfaceMarking& m, double x_mm) {
  const double k = 2.0 * std::numbers::pi / m.wavelength_mm;
  return m.amplitude_mm * k * std::cos(k * x_mm + m.phase_rad);
}

/// The marking as a texture over [−half, half]² (texel centres from −half on, 1 off the line):
/// the coverage of each texel by the line, from its first-order normal distance to the centre line
/// |y − y(x)| / sqrt(1 + y'(x)²) and its distance past the caps, anti-aliased over one texel.
std::shared_ptr<const Texture> marking_texture(const SurfaceMarking& m, double half) {
  auto texture = std::make_shared<Texture>();
  texture->texel_mm = m.texel_mm;
  texture->origin = Eigen::Vector3d(-half, -half, 0.0);
  const int n = static_cast<int>(std::ceil(2.0 * half / m.texel_mm)) + 2;
  texture->image = cv::Mat(n, n, CV_32FC1, cv::Scalar(1.0f));
  const double w2 = 0.5 * m.width_mm;
  for (int i = 0; i < n; ++i) {
    const double x = -half + i * m.texel_mm;
    const double cap = std::max(m.x_min_mm - x, x - m.x_max_mm);  // > 0 beyond the ends
    const double along = std::clamp(0.5 - cap / m.texel_mm, 0.0, 1.0);
    if (along <= 0.0) continue;
    const double yc = marking_y(m, x), slope = marking_slope(m, x);
    const double stretch = std::sqrt(1.0 + slope * slope);
    const int j0 = std::max(0, static_cast<int>((yc - w2 * stretch + half) / m.texel_mm) - 2);
    const int j1 = std::min(n - 1, static_cast<int>((yc + w2 * stretch + half) / m.texel_mm) + 2);
    for (int j = j0; j <= j1; ++j) {
      const double d = std::abs(-half + j * m.texel_mm - yc) / stretch;
      const double across = std::clamp(0.5 - (d - w2) / m.texel_mm, 0.0, 1.0);
      texture->image.at<float>(j, i) =
          static_cast<float>(1.0 - (1.0 - m.darkness) * along * across);
    }
  }
  return texture;
}

/// z of the surface point seen along the z axis through (x, y), closed form per kind.
double surface_z(const ProceduralOptions& o, double x, double y) {
  const double d = o.distance_mm;
  switch (o.kind) {
    case SceneKind::kPlane:
      return d;
    case SceneKind::kTilted:
      return d + x * std::tan(o.tilt_deg * std::numbers::pi / 180.0);
    case SceneKind::kSphere: {
      const double r = d / 3.0, q = r * r - x * x - y * y;
      return q > 0.0 ? d - std::sqrt(q) : 1.5 * d;
    }
    case SceneKind::kTissue:
      return d - tissue_height(x, y, d);
    case SceneKind::kTooth:
      return d - tooth_height(x, y, d);
  }
  return d;
}

}  // namespace

std::vector<Eigen::Vector3d> marking_curve(const ProceduralOptions& options, int samples) {
  check_options(options, "ProceduralOptions");
  check_argument(options.marking.enabled, "marking_curve: the marking is disabled");
  check_argument(samples >= 2, "marking_curve: samples must be >= 2, got ", samples);
  const SurfaceMarking& m = options.marking;
  std::vector<Eigen::Vector3d> curve;
  curve.reserve(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples; ++i) {
    const double x = m.x_min_mm + (m.x_max_mm - m.x_min_mm) * i / (samples - 1);
    const double y = marking_y(m, x);
    curve.emplace_back(x, y, surface_z(options, x, y));
  }
  return curve;
}

void add_procedural(Scene& scene, const ProceduralOptions& options) {
  check_options(options, "ProceduralOptions");
  const double z = options.distance_mm;
  const double half = 1.4 * z + 2.0;  // covers the wide-angle field of both cameras
  scene.set_ambient(options.ambient);
  Material material = options.material;
  if (options.marking.enabled) material.texture = marking_texture(options.marking, half);
  switch (options.kind) {
    case SceneKind::kPlane:
      scene.add_plane({0.0, 0.0, z}, {0.0, 0.0, -1.0}, material);
      break;
    case SceneKind::kTilted: {
      const double a = options.tilt_deg * std::numbers::pi / 180.0;
      scene.add_plane({0.0, 0.0, z}, {std::sin(a), 0.0, -std::cos(a)}, material);
      break;
    }
    case SceneKind::kSphere:
      scene.add_sphere({0.0, 0.0, z}, z / 3.0, material);
      scene.add_plane({0.0, 0.0, 1.5 * z}, {0.0, 0.0, -1.0}, material);
      break;
    case SceneKind::kTissue:
      if (material.specular == 0.0) material.specular = 0.15;
      scene.add_mesh(height_field_mesh([z](double x, double y) { return tissue_height(x, y, z); },
                                       z, half, options.grid),
                     material);
      break;
    case SceneKind::kTooth:
      scene.add_mesh(height_field_mesh([z](double x, double y) { return tooth_height(x, y, z); }, z,
                                       half, options.grid),
                     material);
      break;
  }
}

Scene make_scene(const ProceduralOptions& options) {
  Scene scene;
  add_procedural(scene, options);
  scene.commit();
  return scene;
}

}  // namespace onlinesurg::sim

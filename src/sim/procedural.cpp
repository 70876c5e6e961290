#include "onlinesurg/sim/procedural.hpp"

#include <cmath>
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
  return true;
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

void add_procedural(Scene& scene, const ProceduralOptions& options) {
  check_options(options, "ProceduralOptions");
  const double z = options.distance_mm;
  const double half = 1.4 * z + 2.0;  // covers the wide-angle field of both cameras
  scene.set_ambient(options.ambient);
  Material material = options.material;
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

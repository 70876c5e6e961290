#pragma once
/// Built-in test scenes (Sec. 3.3.7, Fig. 3.18-3.19): planes, a sphere, a tissue-like height field
/// with a vessel groove, and a tooth-like bump, all in front of the left camera (world frame).

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "onlinesurg/sim/scene.hpp"

namespace onlinesurg::sim {

enum class SceneKind {
  kPlane,   ///< fronto-parallel plane at z = distance (the planar test scene of Fig. 3.18)
  kTilted,  ///< plane through (0, 0, distance) rotated by tilt_deg about the camera y axis
  kSphere,  ///< sphere of radius distance/3 centred at z = distance, in front of a plane
            ///< at 1.5·distance
  kTissue,  ///< height field: smooth bumps and a vessel-like groove beside a ridge, mean depth
            ///< distance
  kTooth,   ///< a tooth-like crown with two cusps rising from a plane at z = distance
};

/// Parses "plane", "tilted", "sphere", "tissue", "tooth"; nullopt otherwise.
[[nodiscard]] std::optional<SceneKind> parse_scene_kind(std::string_view name);
[[nodiscard]] const char* to_string(SceneKind kind);

struct ProceduralOptions {
  SceneKind kind = SceneKind::kPlane;  ///< default plane
  double distance_mm = 10.0;           ///< default 10 mm (1 cm, Sec. 3.3.7); range [0.5, 1000]
  double tilt_deg = 30.0;              ///< default 30°; kTilted only, (−80, 80)
  Material material{};    ///< default albedo 0.8, matte (kTissue adds a specular 0.15 when 0)
  double ambient = 0.05;  ///< default 0.05; [0, 1]
  int grid = 240;         ///< default 240; height-field vertices per side, [8, 2048]

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The surface height h(x, y) (mm, towards the camera) of the tissue and tooth height fields, in
/// field coordinates centred on the optical axis; exposed so tests can compare against it.
[[nodiscard]] double tissue_height(double x_mm, double y_mm, double distance_mm);
[[nodiscard]] double tooth_height(double x_mm, double y_mm, double distance_mm);

/// A height-field mesh z = distance − height(x, y) over [−half, half]² with `grid`² vertices,
/// triangles wound so their normals face the camera (−z).
[[nodiscard]] TriangleMesh height_field_mesh(const std::function<double(double, double)>& height,
                                             double distance_mm, double half_extent_mm, int grid);

/// Builds and commits the scene. Throws InvalidArgument for invalid options.
[[nodiscard]] Scene make_scene(const ProceduralOptions& options);
/// Adds the objects of a procedural scene to an existing (uncommitted) scene.
void add_procedural(Scene& scene, const ProceduralOptions& options);

}  // namespace onlinesurg::sim

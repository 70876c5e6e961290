#pragma once
/// Built-in test scenes (Sec. 3.3.7, Fig. 3.18-3.19): planes, a sphere, a tissue-like height field
/// with a vessel groove, and a tooth-like bump, all in front of the left camera (world frame).

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

/// A dark line drawn into the surface's texture: the structure to cut of the reference task
/// (Sec. 1.2, step 4), as a surgeon marks it. Its centre line is the planned curve
/// y = offset + amplitude·sin(2π x / wavelength + phase), x ∈ [x_min, x_max] (left camera frame,
/// mm), projected onto the surface along z (the texture's planar projection), so the marked 3D
/// curve is known in closed form (marking_curve). The line is anti-aliased over one texel,
/// flat-capped.
struct SurfaceMarking {
  bool enabled = false;        ///< default false: the experiments' scenes carry no marking
  double amplitude_mm = 0.8;   ///< default 0.8, mm, |·| ≤ 100
  double wavelength_mm = 8.0;  ///< default 8, mm, (0, 1000]
  double phase_rad = 0.0;      ///< default 0, rad, finite
  double offset_mm = 0.0;      ///< default 0; y of the centre line's axis, mm, |·| ≤ 100
  double x_min_mm = -3.4;      ///< default −3.4; where the line starts, mm
  double x_max_mm = 3.4;       ///< default 3.4; where it ends, mm, > x_min, |·| ≤ 100
  double width_mm = 0.4;       ///< default 0.4 (11 px at 8 mm); line width, mm, (0, 10]
  double darkness = 0.3;       ///< default 0.3; albedo factor on the line, [0, 1)
  double texel_mm = 0.02;      ///< default 0.02; texel size of the drawn texture, mm, (0, 1]

  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct ProceduralOptions {
  SceneKind kind = SceneKind::kPlane;  ///< default plane
  double distance_mm = 10.0;           ///< default 10 mm (1 cm, Sec. 3.3.7); range [0.5, 1000]
  double tilt_deg = 30.0;              ///< default 30°; kTilted only, (−80, 80)
  Material material{};       ///< default albedo 0.8, matte (kTissue adds a specular 0.15 when 0)
  double ambient = 0.05;     ///< default 0.05; [0, 1]
  int grid = 240;            ///< default 240; height-field vertices per side, [8, 2048]
  SurfaceMarking marking{};  ///< default none (disabled)

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The surface height h(x, y) (mm, towards the camera) of the tissue and tooth height fields, in
/// field coordinates centred on the optical axis; exposed so tests can compare against it.
[[nodiscard]] double tissue_height(double x_mm, double y_mm, double distance_mm);
[[nodiscard]] double tooth_height(double x_mm, double y_mm, double distance_mm);

/// The marking's centre line y(x), mm (no range check: any x).
[[nodiscard]] double marking_y(const SurfaceMarking& marking, double x_mm);

/// The marked curve on the scene's surface, exact: `samples` points at equal steps of x over
/// [x_min, x_max], each (x, y(x), z) with z the surface seen along the z axis through (x, y)
/// (closed form of each kind: plane, tilted plane, sphere or its back plane, height field), left
/// camera frame, mm. Throws InvalidArgument for invalid options, a disabled marking or
/// samples < 2.
[[nodiscard]] std::vector<Eigen::Vector3d> marking_curve(const ProceduralOptions& options,
                                                         int samples = 401);

/// A height-field mesh z = distance − height(x, y) over [−half, half]² with `grid`² vertices,
/// triangles wound so their normals face the camera (−z).
[[nodiscard]] TriangleMesh height_field_mesh(const std::function<double(double, double)>& height,
                                             double distance_mm, double half_extent_mm, int grid);

/// Builds and commits the scene. Throws InvalidArgument for invalid options.
[[nodiscard]] Scene make_scene(const ProceduralOptions& options);
/// Adds the objects of a procedural scene to an existing (uncommitted) scene.
void add_procedural(Scene& scene, const ProceduralOptions& options);

}  // namespace onlinesurg::sim

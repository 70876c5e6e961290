#pragma once
/// Scene description files (JSON). Lengths in mm, angles in degrees, frame = left camera.
///
/// ```json
/// {
///   "ambient": 0.05,
///   "objects": [
///     {"type": "plane", "point": [0, 0, 12], "normal": [0, 0, -1],
///      "material": {"albedo": 0.8, "specular": 0.0, "shininess": 20,
///                   "texture": {"file": "vessels.png", "texel_mm": 0.02, "origin": [0, 0, 0],
///                               "u_axis": [1, 0, 0], "v_axis": [0, 1, 0]}}},
///     {"type": "sphere", "center": [1, 0, 9], "radius": 2},
///     {"type": "mesh", "file": "bunny.ply", "size": 8, "center": [0, 0, 10],
///      "rotation": [180, 0, 0]},
///     {"type": "tissue", "distance": 10}
///   ],
///   "projector": {"position": [0.6, 0.6, 0], "rotation": 0, "tilt": [0, 0], "intensity": 80}
/// }
/// ```
/// Object types: plane, sphere, mesh (file relative to the scene file; optional "size" = largest
/// side after scaling, "center", "rotation" = x-y-z Euler angles about the mesh centre, or a plain
/// "scale" and "translation"), and the procedural kinds tilted/tissue/tooth ("distance", "tilt",
/// "grid"). A material's optional texture (image file relative to the scene file, grey, scaled to
/// [0, 1]) multiplies the albedo by planar projection (see Texture). Unknown keys are errors, so a
/// typo never passes silently.

#include <filesystem>
#include <optional>
#include <string>

#include "onlinesurg/io/json.hpp"
#include "onlinesurg/sim/projector.hpp"
#include "onlinesurg/sim/scene.hpp"

namespace onlinesurg::sim {

struct SceneDescription {
  Scene scene;                                  ///< committed
  std::optional<ProjectorPlacement> projector;  ///< when the file has a "projector" block
};

/// Parses a scene; mesh paths are relative to `base_dir`; `source` names the file in errors.
/// Throws InputError for unknown keys or types, wrong value types, missing mesh files and
/// degenerate geometry.
[[nodiscard]] SceneDescription parse_scene(const io::Json& json,
                                           const std::filesystem::path& base_dir,
                                           const std::string& source);
/// Reads and parses a scene file.
[[nodiscard]] SceneDescription read_scene_file(const std::filesystem::path& path);

}  // namespace onlinesurg::sim

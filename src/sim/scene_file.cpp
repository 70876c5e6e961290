#include "onlinesurg/sim/scene_file.hpp"

#include <array>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json_fields.hpp"
#include "onlinesurg/sim/mesh_io.hpp"
#include "onlinesurg/sim/procedural.hpp"

namespace onlinesurg::sim {
namespace {

std::shared_ptr<const Texture> texture(const io::Json& j, const std::string& where,
                                       const std::filesystem::path& base_dir,
                                       const std::string& source) {
  io::json_check_keys(j, {"file", "texel_mm", "origin", "u_axis", "v_axis"}, where, source);
  std::filesystem::path file = io::json_get<std::string>(j, "file", source);
  if (file.is_relative()) file = base_dir / file;
  auto t = std::make_shared<Texture>();
  t->image = Texture::from_image(io::read_image(file, io::ImageMode::kGray));
  t->texel_mm = io::json_get_or<double>(j, "texel_mm", t->texel_mm, source);
  t->origin = io::json_vec3_or(j, "origin", {0, 0, 0}, where, source);
  t->u_axis = io::json_vec3_or(j, "u_axis", {1, 0, 0}, where, source).normalized();
  t->v_axis = io::json_vec3_or(j, "v_axis", {0, 1, 0}, where, source).normalized();
  std::string why;
  if (!t->is_valid(&why)) throw InputError(source, where + ": " + why);
  return t;
}

Material material(const io::Json& object, const std::string& where,
                  const std::filesystem::path& base_dir, const std::string& source) {
  Material m;
  if (!object.contains("material")) return m;
  const io::Json& j = object["material"];
  io::json_check_keys(j, {"albedo", "specular", "shininess", "texture"}, where + ".material",
                      source);
  m.albedo = io::json_get_or<double>(j, "albedo", m.albedo, source);
  m.specular = io::json_get_or<double>(j, "specular", m.specular, source);
  m.shininess = io::json_get_or<double>(j, "shininess", m.shininess, source);
  if (j.contains("texture"))
    m.texture = texture(j["texture"], where + ".material.texture", base_dir, source);
  std::string why;
  if (!m.is_valid(&why)) throw InputError(source, where + ".material: " + why);
  return m;
}

Eigen::Matrix3d euler_deg(const Eigen::Vector3d& angles) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  return (Eigen::AngleAxisd(angles.z() * kDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(angles.y() * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(angles.x() * kDeg, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void add_object(Scene& scene, const io::Json& o, std::size_t index,
                const std::filesystem::path& base_dir, const std::string& source) {
  const std::string where = "objects[" + std::to_string(index) + "]";
  if (!o.is_object()) throw InputError(source, where + " must be a JSON object");
  const std::string type = io::json_get<std::string>(o, "type", source);
  try {
    if (type == "plane") {
      io::json_check_keys(o, {"type", "point", "normal", "material"}, where, source);
      scene.add_plane(io::json_vec3_or(o, "point", {0, 0, 10}, where, source),
                      io::json_vec3_or(o, "normal", {0, 0, -1}, where, source),
                      material(o, where, base_dir, source));
    } else if (type == "sphere") {
      io::json_check_keys(o, {"type", "center", "radius", "material"}, where, source);
      scene.add_sphere(io::json_vec3_or(o, "center", {0, 0, 10}, where, source),
                       io::json_get<double>(o, "radius", source),
                       material(o, where, base_dir, source));
    } else if (type == "mesh") {
      io::json_check_keys(
          o, {"type", "file", "size", "center", "rotation", "scale", "translation", "material"},
          where, source);
      std::filesystem::path file = io::json_get<std::string>(o, "file", source);
      if (file.is_relative()) file = base_dir / file;
      TriangleMesh mesh = load_mesh(file);
      const Eigen::Vector3d centre = io::json_vec3_or(o, "center", {0, 0, 10}, where, source);
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      if (o.contains("size")) {
        if (o.contains("scale") || o.contains("translation")) {
          throw InputError(source, where + ": give either size/center or scale/translation");
        }
        mesh = fit_mesh(mesh, io::json_get<double>(o, "size", source), Eigen::Vector3d::Zero());
        pose.linear() = euler_deg(io::json_vec3_or(o, "rotation", {0, 0, 0}, where, source));
        pose.translation() = centre;
      } else {
        const double scale = io::json_get_or<double>(o, "scale", 1.0, source);
        if (!(scale > 0.0 && std::isfinite(scale)))
          throw InputError(source, where + ": scale must be > 0");
        for (auto& v : mesh.vertices) v *= static_cast<float>(scale);
        pose.linear() = euler_deg(io::json_vec3_or(o, "rotation", {0, 0, 0}, where, source));
        pose.translation() = io::json_vec3_or(o, "translation", {0, 0, 0}, where, source);
      }
      for (const auto& v : mesh.vertices) {  // float overflow of a huge size or scale
        if (!v.allFinite()) throw InputError(source, where + ": the scaled mesh is not finite");
      }
      scene.add_mesh(mesh, material(o, where, base_dir, source), pose);
    } else if (const std::optional<SceneKind> kind = parse_scene_kind(type)) {
      io::json_check_keys(o, {"type", "distance", "tilt", "grid", "material"}, where, source);
      ProceduralOptions p;
      p.kind = *kind;
      p.distance_mm = io::json_get_or<double>(o, "distance", p.distance_mm, source);
      p.tilt_deg = io::json_get_or<double>(o, "tilt", p.tilt_deg, source);
      p.grid = io::json_get_or<int>(o, "grid", p.grid, source);
      p.material = material(o, where, base_dir, source);
      p.ambient = scene.ambient();
      add_procedural(scene, p);
    } else {
      throw InputError(source, where + ": unknown object type '" + type +
                                   "' (plane, sphere, mesh, tilted, sphere, tissue, tooth)");
    }
  } catch (const InputError&) {
    throw;
  } catch (const InvalidArgument& e) {
    throw InputError(source, where + ": " + e.what());
  }
}

}  // namespace

SceneDescription parse_scene(const io::Json& json, const std::filesystem::path& base_dir,
                             const std::string& source) {
  io::json_check_keys(json, {"ambient", "objects", "projector"}, "scene", source);
  SceneDescription out;
  const double ambient = io::json_get_or<double>(json, "ambient", 0.05, source);
  if (!(ambient >= 0.0 && ambient <= 1.0)) throw InputError(source, "ambient must be in [0, 1]");
  out.scene.set_ambient(ambient);
  const io::Json& objects = io::json_at(json, "objects", source);
  if (!objects.is_array() || objects.empty())
    throw InputError(source, "'objects' must be a non-empty array");
  check_limit(objects.size(), input_limits().max_items, source, "scene objects", "max_items");
  for (std::size_t i = 0; i < objects.size(); ++i) {
    add_object(out.scene, objects[i], i, base_dir, source);
    out.scene.set_ambient(ambient);  // procedural objects set it too
    // Many large meshes or 2048² procedural grids would exhaust memory in the BVH build.
    check_limit(out.scene.triangle_count(), input_limits().max_items, source, "scene triangles",
                "max_items");
  }
  if (json.contains("projector")) {
    const io::Json& p = json["projector"];
    io::json_check_keys(p, {"position", "rotation", "tilt", "intensity"}, "projector", source);
    ProjectorPlacement placement;
    placement.position_mm =
        io::json_vec3_or(p, "position", placement.position_mm, "projector", source);
    placement.rotation_deg = io::json_get_or<double>(p, "rotation", 0.0, source);
    const std::vector<double> tilt =
        io::json_get_or<std::vector<double>>(p, "tilt", {0.0, 0.0}, source);
    if (tilt.size() != 2)
      throw InputError(source, "projector: 'tilt' must have 2 numbers (about x, about y)");
    placement.tilt_x_deg = tilt[0];
    placement.tilt_y_deg = tilt[1];
    placement.intensity = io::json_get_or<double>(p, "intensity", placement.intensity, source);
    std::string why;
    if (!placement.is_valid(&why)) throw InputError(source, "projector: " + why);
    out.projector = placement;
  }
  out.scene.commit();
  return out;
}

SceneDescription read_scene_file(const std::filesystem::path& path) {
  const io::Json json = io::read_json(path);
  return parse_scene(json, path.parent_path(), path.string());
}

}  // namespace onlinesurg::sim

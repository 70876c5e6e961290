#pragma once
/// The geometry the simulator ray-traces (dissertation Sec. 3.3.3): analytic planes and spheres,
/// intersected in double precision, and triangle meshes, intersected through Embree 3.
///
/// All geometry lives in one world frame, in mm. The simulator uses the left camera frame as the
/// world frame (x right, y down, z forward). Surfaces are the boundaries of solids: a plane bounds
/// the half-space behind its normal, a sphere its ball, a closed mesh its inside (outward normals
/// by counter-clockwise winding). Shading is two-sided; the sides matter only for viewpoint checks.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace onlinesurg::sim {

/// A grey texture modulating the albedo, mapped by planar projection: a world point p has texel
/// coordinates (u, v) = ((p − origin)·u_axis, (p − origin)·v_axis) / texel_mm, texel centres at
/// integers, tiled in both directions and sampled bilinearly. Works for any object; for a plane
/// choose axes in the plane.
struct Texture {
  cv::Mat image;           ///< CV_32FC1, values in [0, 1] (from_image converts 8/16-bit images)
  double texel_mm = 0.05;  ///< default 0.05 mm per texel, > 0
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();   ///< default world origin
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();  ///< default world x; unit
  Eigen::Vector3d v_axis = Eigen::Vector3d::UnitY();  ///< default world y

  /// An 8-bit, 16-bit or float grey (or colour, converted to grey) image scaled to [0, 1]. Throws
  /// InvalidArgument for an empty image or another depth.
  [[nodiscard]] static cv::Mat from_image(const cv::Mat& image);
  /// The texture value at a world point (bilinear, tiled).
  [[nodiscard]] double value_at(const Eigen::Vector3d& point) const;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Surface reflectance: Lambertian albedo plus an optional Phong highlight.
struct Material {
  double albedo = 0.8;      ///< default 0.8; diffuse reflectance, [0, 1]
  double specular = 0.0;    ///< default 0 (matte); Phong coefficient k_s, [0, 1]
  double shininess = 20.0;  ///< default 20; Phong exponent, > 0
  /// default none; when set the diffuse reflectance at p is albedo · texture(p)
  std::shared_ptr<const Texture> texture = nullptr;

  /// The diffuse reflectance at a world point.
  [[nodiscard]] double albedo_at(const Eigen::Vector3d& point) const {
    return texture ? albedo * texture->value_at(point) : albedo;
  }
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// An indexed triangle mesh, vertices in mm.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, counter-clockwise seen from outside

  /// Axis-aligned bounds {min, max}; zero when empty.
  [[nodiscard]] std::pair<Eigen::Vector3f, Eigen::Vector3f> bounds() const;
};

/// The closest intersection of a ray with the scene.
struct Hit {
  double t = 0.0;                                   ///< ray parameter (mm along a unit direction)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< world point, mm
  Eigen::Vector3d normal =
      Eigen::Vector3d::UnitZ();  ///< unit shading normal, facing the ray origin
  bool front_face = true;        ///< the ray met the outside of the solid
  int object = -1;               ///< index of the object hit
};

/// A scene of planes, spheres and meshes. Build it with add_*(), then commit() once; after that
/// intersect()/occluded() are const and safe to call from many threads at once.
/// Adding an object after commit() requires another commit().
class Scene {
 public:
  Scene();
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// A plane through `point` with outward `normal` (need not be unit). Throws InvalidArgument for a
  /// zero or non-finite normal. Returns the object index.
  int add_plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                const Material& material = {});
  /// A sphere; throws InvalidArgument unless radius > 0 and all values are finite.
  int add_sphere(const Eigen::Vector3d& center, double radius, const Material& material = {});
  /// A mesh placed by `T_world_mesh` (vertices are transformed on insertion). Throws
  /// InvalidArgument for non-finite vertices, indices out of range, or no triangle of non-zero
  /// area; zero-area triangles are dropped.
  int add_mesh(const TriangleMesh& mesh, const Material& material = {},
               const Eigen::Isometry3d& T_world_mesh = Eigen::Isometry3d::Identity());

  /// Adds every object of the committed scene `base`, in its order, sharing its meshes instead
  /// of copying them: base's Embree acceleration structure is instanced (identity transform),
  /// so a scene of static geometry plus a few moving meshes builds only the moving ones on
  /// commit(). Planes and spheres are copied. Hits are the same as with base's objects added
  /// directly (same objects, same triangles). Returns the index here of base's first object.
  /// Throws InvalidArgument when base is null or not committed, or when another instanced scene
  /// lives on a different Embree device. base must not change while this scene lives.
  int add_scene(std::shared_ptr<const Scene> base);

  /// Ambient light as a fraction of full intensity; default 0.05, range [0, 1].
  void set_ambient(double ambient);
  [[nodiscard]] double ambient() const noexcept { return ambient_; }

  /// Builds the acceleration structure. Throws InvalidArgument for an empty scene.
  void commit();
  [[nodiscard]] bool committed() const noexcept { return committed_; }

  /// Closest hit with t in (t_min, t_max) of the ray origin + t·direction (direction unit length).
  [[nodiscard]] std::optional<Hit> intersect(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction, double t_min = 0.0,
                                             double t_max = 1e30) const;
  /// True when anything lies on the ray in (t_min, t_max) (a shadow ray).
  [[nodiscard]] bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double t_min, double t_max) const;

  /// Closest hits of many rays at once (Embree ray streams, marked coherent): the same results as
  /// intersect() per ray, faster for camera rays. All spans must have the same size.
  void intersect_batch(std::span<const Eigen::Vector3d> origins,
                       std::span<const Eigen::Vector3d> directions, double t_min,
                       std::span<std::optional<Hit>> hits) const;
  /// occluded() for many rays; `blocked[i]` is 1 when ray i is blocked in (t_min, t_max[i]).
  void occluded_batch(std::span<const Eigen::Vector3d> origins,
                      std::span<const Eigen::Vector3d> directions, double t_min,
                      std::span<const double> t_max, std::span<std::uint8_t> blocked) const;

  /// Throws InvalidArgument (naming `what`) when `point` lies inside a solid: behind a plane,
  /// inside a sphere, or inside a mesh (most probe rays leave through back faces).
  void check_viewpoint(const Eigen::Vector3d& point, const std::string& what) const;

  [[nodiscard]] std::size_t object_count() const noexcept { return objects_.size(); }
  [[nodiscard]] std::size_t triangle_count() const noexcept;
  [[nodiscard]] const Material& material(int object) const;

 private:
  enum class Kind { kPlane, kSphere, kMesh, kInstanced };
  struct Object {
    Kind kind;
    Material material;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< plane point / sphere centre
    Eigen::Vector3d n = Eigen::Vector3d::Zero();  ///< plane unit normal
    double radius = 0.0;
    int mesh = -1;  ///< index into meshes_
  };
  /// A scene added by add_scene: its objects are objects_[first, first + base->object_count()).
  struct Instance {
    std::shared_ptr<const Scene> base;
    int first = 0;
  };
  struct Mesh {
    std::vector<Eigen::Vector3f> vertices;
    std::vector<Eigen::Vector3f> normals;  ///< per-vertex, area weighted (smooth shading)
    std::vector<Eigen::Vector3i> triangles;
    int object = -1;
  };
  struct Embree;

  [[nodiscard]] Hit mesh_hit(unsigned geometry, unsigned primitive, float u, float v, float t,
                             const Eigen::Vector3d& direction) const;
  /// mesh_hit of an Embree hit, in an instanced scene when `instance` is a valid geometry ID.
  [[nodiscard]] Hit embree_hit(unsigned instance, unsigned geometry, unsigned primitive, float u,
                               float v, float t, const Eigen::Vector3d& direction) const;
  [[nodiscard]] std::optional<Hit> intersect_analytic(const Eigen::Vector3d& origin,
                                                      const Eigen::Vector3d& direction,
                                                      double t_min, double t_max) const;

  std::vector<Object> objects_;
  std::vector<Mesh> meshes_;
  std::vector<Instance> instances_;  // before embree_: our Embree scene references theirs
  std::unique_ptr<Embree> embree_;
  double ambient_ = 0.05;
  bool committed_ = false;
};

}  // namespace onlinesurg::sim

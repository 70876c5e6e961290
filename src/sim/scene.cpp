#include "onlinesurg/sim/scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::sim {

cv::Mat Texture::from_image(const cv::Mat& image) {
  check_argument(!image.empty(), "Texture::from_image: empty image");
  const int depth = image.depth();
  check_argument(depth == CV_8U || depth == CV_16U || depth == CV_32F,
                 "Texture::from_image: 8-bit, 16-bit or float image expected");
  cv::Mat grey = image;
  if (image.channels() != 1) {
    std::vector<cv::Mat> planes;
    cv::split(image, planes);
    cv::Mat sum(image.size(), CV_32FC1, cv::Scalar(0));
    for (const cv::Mat& plane : planes) {
      cv::Mat f;
      plane.convertTo(f, CV_32F);
      sum += f;
    }
    grey = sum / static_cast<double>(planes.size());
  }
  const double scale = depth == CV_8U ? 1.0 / 255.0 : depth == CV_16U ? 1.0 / 65535.0 : 1.0;
  cv::Mat out;
  grey.convertTo(out, CV_32F, scale);
  return out;
}

double Texture::value_at(const Eigen::Vector3d& point) const {
  const Eigen::Vector3d d = point - origin;
  const double u = d.dot(u_axis) / texel_mm;
  const double v = d.dot(v_axis) / texel_mm;
  const double fu = std::floor(u);
  const double fv = std::floor(v);
  const double au = u - fu;
  const double av = v - fv;
  const auto wrap = [](double i, int n) {
    const auto k = static_cast<long long>(i) % n;
    return static_cast<int>(k < 0 ? k + n : k);
  };
  const int c0 = wrap(fu, image.cols);
  const int c1 = wrap(fu + 1.0, image.cols);
  const int r0 = wrap(fv, image.rows);
  const int r1 = wrap(fv + 1.0, image.rows);
  const auto at = [this](int r, int c) { return static_cast<double>(image.at<float>(r, c)); };
  return (1.0 - av) * ((1.0 - au) * at(r0, c0) + au * at(r0, c1)) +
         av * ((1.0 - au) * at(r1, c0) + au * at(r1, c1));
}

bool Texture::is_valid(std::string* why) const {
  if (image.empty() || image.type() != CV_32FC1)
    return invalid(why, "texture image must be a non-empty CV_32FC1 (see Texture::from_image)");
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(image, &lo, &hi);
  if (!(lo >= 0.0 && hi <= 1.0) || !cv::checkRange(image))
    return invalid(why, detail::concat("texture values must be in [0, 1], got ", lo, "..", hi));
  if (!(texel_mm > 0.0 && std::isfinite(texel_mm)))
    return invalid(why, detail::concat("texel_mm must be > 0, got ", texel_mm));
  if (!origin.allFinite()) return invalid(why, "texture origin must be finite");
  for (const Eigen::Vector3d* axis : {&u_axis, &v_axis}) {
    if (!axis->allFinite() || std::abs(axis->norm() - 1.0) > 1e-9)
      return invalid(why, "texture u_axis and v_axis must be unit vectors");
  }
  return true;
}

bool Material::is_valid(std::string* why) const {
  if (!(albedo >= 0.0 && albedo <= 1.0))
    return invalid(why, detail::concat("albedo must be in [0, 1], got ", albedo));
  if (!(specular >= 0.0 && specular <= 1.0)) {
    return invalid(why, detail::concat("specular must be in [0, 1], got ", specular));
  }
  if (!(shininess > 0.0 && std::isfinite(shininess))) {
    return invalid(why, detail::concat("shininess must be > 0, got ", shininess));
  }
  if (texture) {
    std::string texture_why;
    if (!texture->is_valid(&texture_why)) return invalid(why, texture_why);
  }
  return true;
}

std::pair<Eigen::Vector3f, Eigen::Vector3f> TriangleMesh::bounds() const {
  if (vertices.empty()) return {Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()};
  Eigen::Vector3f lo = vertices.front();
  Eigen::Vector3f hi = lo;
  for (const auto& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

/// The Embree device and scene; geometry IDs are indices into Scene::meshes_.
struct Scene::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  /// A new device, or `shared` (retained) when given: instanced scenes must share a device.
  explicit Embree(RTCDevice shared = nullptr) {
    if (shared != nullptr) {
      rtcRetainDevice(shared);
      device = shared;
      return;
    }
    device = rtcNewDevice("threads=1");
    if (device == nullptr) throw std::runtime_error("Embree: rtcNewDevice failed");
  }
  ~Embree() {
    if (scene != nullptr) rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  Embree(const Embree&) = delete;
  Embree& operator=(const Embree&) = delete;
};

Scene::Scene() = default;
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

int Scene::add_plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                     const Material& material) {
  check_options(material, "plane material");
  check_argument(point.allFinite() && normal.allFinite(),
                 "add_plane: point and normal must be finite");
  check_argument(normal.norm() > 1e-12,
                 "add_plane: the normal must not be zero (degenerate plane)");
  Object o{Kind::kPlane, material};
  o.a = point;
  o.n = normal.normalized();
  objects_.push_back(o);
  committed_ = false;
  return static_cast<int>(objects_.size()) - 1;
}

int Scene::add_sphere(const Eigen::Vector3d& center, double radius, const Material& material) {
  check_options(material, "sphere material");
  check_argument(center.allFinite(), "add_sphere: the centre must be finite");
  check_argument(std::isfinite(radius) && radius > 0.0, "add_sphere: radius must be > 0 mm, got ",
                 radius);
  Object o{Kind::kSphere, material};
  o.a = center;
  o.radius = radius;
  objects_.push_back(o);
  committed_ = false;
  return static_cast<int>(objects_.size()) - 1;
}

int Scene::add_mesh(const TriangleMesh& mesh, const Material& material,
                    const Eigen::Isometry3d& T_world_mesh) {
  check_options(material, "mesh material");
  check_argument(T_world_mesh.matrix().allFinite(), "add_mesh: the pose must be finite");
  Mesh m;
  m.vertices.reserve(mesh.vertices.size());
  const Eigen::Isometry3f T = T_world_mesh.cast<float>();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    check_argument(mesh.vertices[i].allFinite(), "add_mesh: vertex ", i, " is not finite");
    m.vertices.push_back(T * mesh.vertices[i]);
  }
  const int n = static_cast<int>(m.vertices.size());
  m.normals.assign(m.vertices.size(), Eigen::Vector3f::Zero());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& tri = mesh.triangles[i];
    check_argument(tri.minCoeff() >= 0 && tri.maxCoeff() < n, "add_mesh: triangle ", i,
                   " has a vertex index outside [0, ", n, ")");
    const Eigen::Vector3f area =
        (m.vertices[tri[1]] - m.vertices[tri[0]]).cross(m.vertices[tri[2]] - m.vertices[tri[0]]);
    if (!(area.norm() > 0.0f)) continue;  // degenerate: no normal, no area
    m.triangles.push_back(tri);
    for (int k = 0; k < 3; ++k) m.normals[tri[k]] += area;
  }
  check_argument(!m.triangles.empty(), "add_mesh: the mesh has no triangle of non-zero area (",
                 mesh.triangles.size(), " given)");
  for (auto& v : m.normals) {
    const float len = v.norm();
    if (len > 0.0f) v /= len;
  }
  Object o{Kind::kMesh, material};
  o.mesh = static_cast<int>(meshes_.size());
  objects_.push_back(o);
  m.object = static_cast<int>(objects_.size()) - 1;
  meshes_.push_back(std::move(m));
  committed_ = false;
  return m.object;
}

int Scene::add_scene(std::shared_ptr<const Scene> base) {
  check_argument(base != nullptr && base->committed(),
                 "Scene::add_scene: the base scene must be committed");
  check_argument(base->instances_.empty(), "Scene::add_scene: the base scene instances others");
  for (const Instance& other : instances_) {
    check_argument(other.base->embree_ == nullptr || base->embree_ == nullptr ||
                       other.base->embree_->device == base->embree_->device,
                   "Scene::add_scene: instanced scenes must share an Embree device");
  }
  const int first = static_cast<int>(objects_.size());
  for (const Object& o : base->objects_) {
    Object copy = o;
    if (o.kind == Kind::kMesh) {
      copy.kind = Kind::kInstanced;
      copy.mesh = -1;
    }
    objects_.push_back(copy);
  }
  instances_.push_back({std::move(base), first});
  committed_ = false;
  return first;
}

void Scene::set_ambient(double ambient) {
  check_argument(ambient >= 0.0 && ambient <= 1.0, "ambient must be in [0, 1], got ", ambient);
  ambient_ = ambient;
}

std::size_t Scene::triangle_count() const noexcept {
  std::size_t count = 0;
  for (const auto& m : meshes_) count += m.triangles.size();
  for (const auto& instance : instances_) count += instance.base->triangle_count();
  return count;
}

const Material& Scene::material(int object) const {
  check_argument(object >= 0 && object < static_cast<int>(objects_.size()),
                 "Scene::material: no object ", object);
  return objects_[static_cast<std::size_t>(object)].material;
}

void Scene::commit() {
  check_argument(!objects_.empty(), "Scene::commit: the scene has no objects");
  embree_.reset();
  RTCDevice shared = nullptr;  // the device of the instanced scenes
  for (const Instance& instance : instances_) {
    if (instance.base->embree_ != nullptr) shared = instance.base->embree_->device;
  }
  if (!meshes_.empty() || shared != nullptr) {
    embree_ = std::make_unique<Embree>(shared);
    embree_->scene = rtcNewScene(embree_->device);
    rtcSetSceneBuildQuality(embree_->scene, RTC_BUILD_QUALITY_HIGH);
    // Watertight ray-triangle tests: without them a ray that meets a shared edge exactly can slip
    // between its two triangles (the laparoscope's pixel-centre rays on the image anti-diagonal
    // lie in the plane of the tissue grid's central diagonal edges: a dotted black line).
    rtcSetSceneFlags(embree_->scene, RTC_SCENE_FLAG_ROBUST);
    for (std::size_t i = 0; i < meshes_.size(); ++i) {
      const Mesh& m = meshes_[i];
      RTCGeometry geometry = rtcNewGeometry(embree_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
      // Shared buffers: Embree reads our arrays directly (float3 with stride 12, int3 with stride
      // 12). Embree may read 16 bytes at the last vertex, so the vertex array gets one spare
      // element.
      meshes_[i].vertices.reserve(m.vertices.size() + 1);
      rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                 m.vertices.data(), 0, sizeof(Eigen::Vector3f), m.vertices.size());
      rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                 m.triangles.data(), 0, sizeof(Eigen::Vector3i),
                                 m.triangles.size());
      rtcCommitGeometry(geometry);
      rtcAttachGeometryByID(embree_->scene, geometry, static_cast<unsigned>(i));
      rtcReleaseGeometry(geometry);
    }
    // Instances get the geometry IDs after the meshes: meshes_.size() + index into instances_.
    for (std::size_t k = 0; k < instances_.size(); ++k) {
      if (instances_[k].base->embree_ == nullptr) continue;  // planes and spheres only
      RTCGeometry geometry = rtcNewGeometry(embree_->device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(geometry, instances_[k].base->embree_->scene);
      static constexpr float kIdentity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
      rtcSetGeometryTransform(geometry, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, kIdentity);
      rtcCommitGeometry(geometry);
      rtcAttachGeometryByID(embree_->scene, geometry, static_cast<unsigned>(meshes_.size() + k));
      rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(embree_->scene);
    if (rtcGetDeviceError(embree_->device) != RTC_ERROR_NONE)
      throw std::runtime_error("Embree: scene build failed");
  }
  committed_ = true;
}

std::optional<Hit> Scene::intersect_analytic(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& direction, double t_min,
                                             double t_max) const {
  std::optional<Hit> best;
  double best_t = t_max;
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const Object& o = objects_[i];
    if (o.kind == Kind::kPlane) {
      const double denom = o.n.dot(direction);
      if (denom == 0.0) continue;
      const double t = o.n.dot(o.a - origin) / denom;
      if (t > t_min && t < best_t) {
        best_t = t;
        best = Hit{t, origin + t * direction, denom < 0.0 ? o.n : Eigen::Vector3d(-o.n),
                   denom < 0.0, static_cast<int>(i)};
      }
    } else if (o.kind == Kind::kSphere) {
      const Eigen::Vector3d oc = origin - o.a;
      const double b = oc.dot(direction);
      const double c = oc.squaredNorm() - o.radius * o.radius;
      const double disc = b * b - c;
      if (disc < 0.0) continue;
      const double root = std::sqrt(disc);
      // Stable pair of roots: q = -b ∓ root; t1 = q, t2 = c / q.
      const double q = b > 0.0 ? -b - root : -b + root;
      std::array<double, 2> ts{q, q != 0.0 ? c / q : q};
      if (ts[0] > ts[1]) std::swap(ts[0], ts[1]);
      for (const double t : ts) {
        if (t > t_min && t < best_t) {
          best_t = t;
          const Eigen::Vector3d p = origin + t * direction;
          const Eigen::Vector3d outward = (p - o.a) / o.radius;
          const bool front = outward.dot(direction) < 0.0;
          best = Hit{t, p, front ? outward : Eigen::Vector3d(-outward), front, static_cast<int>(i)};
          break;
        }
      }
    }
  }
  return best;
}

std::optional<Hit> Scene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                    double t_min, double t_max) const {
  check_argument(committed_, "Scene::intersect: commit() the scene first");
  std::optional<Hit> best = intersect_analytic(origin, direction, t_min, t_max);
  if (embree_ == nullptr) return best;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = static_cast<float>(std::min(best ? best->t : t_max, 3e38));
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(embree_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return best;
  return embree_hit(rh.hit.instID[0], rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v, rh.ray.tfar,
                    direction);
}

Hit Scene::embree_hit(unsigned instance, unsigned geometry, unsigned primitive, float u, float v,
                      float t, const Eigen::Vector3d& direction) const {
  if (instance == RTC_INVALID_GEOMETRY_ID) return mesh_hit(geometry, primitive, u, v, t, direction);
  const Instance& in = instances_[instance - meshes_.size()];
  Hit hit = in.base->mesh_hit(geometry, primitive, u, v, t, direction);
  hit.object += in.first;
  return hit;
}

Hit Scene::mesh_hit(unsigned geometry, unsigned primitive, float u, float v, float t,
                    const Eigen::Vector3d& direction) const {
  const Mesh& m = meshes_[geometry];
  const Eigen::Vector3i& tri = m.triangles[primitive];
  const Eigen::Vector3f& p0 = m.vertices[tri[0]];
  const Eigen::Vector3f& p1 = m.vertices[tri[1]];
  const Eigen::Vector3f& p2 = m.vertices[tri[2]];
  const Eigen::Vector3d geometric = (p1 - p0).cross(p2 - p0).cast<double>();
  Eigen::Vector3d shading =
      ((1.0f - u - v) * m.normals[tri[0]] + u * m.normals[tri[1]] + v * m.normals[tri[2]])
          .cast<double>();
  if (!(shading.norm() > 0.0)) shading = geometric;
  shading.normalize();
  const bool front = geometric.dot(direction) < 0.0;
  if (shading.dot(direction) > 0.0) shading = -shading;
  // The hit point from the barycentrics (on the triangle, not t·direction, for exact shadow
  // origins).
  const Eigen::Vector3d point = ((1.0f - u - v) * p0 + u * p1 + v * p2).cast<double>();
  return Hit{t, point, shading, front, m.object};
}

namespace {
void fill_ray(RTCRay& ray, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
              double t_min, double t_max) {
  ray.org_x = static_cast<float>(origin.x());
  ray.org_y = static_cast<float>(origin.y());
  ray.org_z = static_cast<float>(origin.z());
  ray.dir_x = static_cast<float>(direction.x());
  ray.dir_y = static_cast<float>(direction.y());
  ray.dir_z = static_cast<float>(direction.z());
  ray.tnear = static_cast<float>(t_min);
  ray.tfar = static_cast<float>(std::min(t_max, 3e38));
  ray.mask = 0xFFFFFFFFu;
  ray.flags = 0;
  ray.time = 0.0f;
}
}  // namespace

void Scene::intersect_batch(std::span<const Eigen::Vector3d> origins,
                            std::span<const Eigen::Vector3d> directions, double t_min,
                            std::span<std::optional<Hit>> hits) const {
  check_argument(committed_, "Scene::intersect_batch: commit() the scene first");
  check_argument(origins.size() == directions.size() && hits.size() == origins.size(),
                 "Scene::intersect_batch: spans of different sizes");
  for (std::size_t i = 0; i < origins.size(); ++i) {
    hits[i] = directions[i].allFinite() ? intersect_analytic(origins[i], directions[i], t_min, 1e30)
                                        : std::nullopt;
  }
  if (embree_ == nullptr) return;
  thread_local std::vector<RTCRayHit> rays;
  rays.resize(origins.size());
  for (std::size_t i = 0; i < origins.size(); ++i) {
    RTCRayHit& rh = rays[i];
    const bool valid = directions[i].allFinite();
    fill_ray(rh.ray, valid ? origins[i] : Eigen::Vector3d::Zero(),
             valid ? directions[i] : Eigen::Vector3d::UnitZ(), t_min, hits[i] ? hits[i]->t : 1e30);
    if (!valid) rh.ray.tfar = -1.0f;  // Embree skips rays with tfar < tnear
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect1M(embree_->scene, &context, rays.data(), static_cast<unsigned>(rays.size()),
                 sizeof(RTCRayHit));
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const RTCRayHit& rh = rays[i];
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    hits[i] = embree_hit(rh.hit.instID[0], rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v,
                         rh.ray.tfar, directions[i]);
  }
}

void Scene::occluded_batch(std::span<const Eigen::Vector3d> origins,
                           std::span<const Eigen::Vector3d> directions, double t_min,
                           std::span<const double> t_max, std::span<std::uint8_t> blocked) const {
  check_argument(committed_, "Scene::occluded_batch: commit() the scene first");
  check_argument(origins.size() == directions.size() && t_max.size() == origins.size() &&
                     blocked.size() == origins.size(),
                 "Scene::occluded_batch: spans of different sizes");
  for (std::size_t i = 0; i < origins.size(); ++i) {
    blocked[i] = intersect_analytic(origins[i], directions[i], t_min, t_max[i]) ? 1 : 0;
  }
  if (embree_ == nullptr) return;
  thread_local std::vector<RTCRay> rays;
  rays.resize(origins.size());
  for (std::size_t i = 0; i < origins.size(); ++i) {
    fill_ray(rays[i], origins[i], directions[i], t_min, t_max[i]);
    if (blocked[i] != 0) rays[i].tfar = -1.0f;  // already known: skip
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1M(embree_->scene, &context, rays.data(), static_cast<unsigned>(rays.size()),
                sizeof(RTCRay));
  for (std::size_t i = 0; i < origins.size(); ++i) {
    if (blocked[i] == 0 && rays[i].tfar == -std::numeric_limits<float>::infinity()) blocked[i] = 1;
  }
}

bool Scene::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min,
                     double t_max) const {
  check_argument(committed_, "Scene::occluded: commit() the scene first");
  if (intersect_analytic(origin, direction, t_min, t_max)) return true;
  if (embree_ == nullptr) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray{};
  fill_ray(ray, origin, direction, t_min, t_max);
  rtcOccluded1(embree_->scene, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

void Scene::check_viewpoint(const Eigen::Vector3d& point, const std::string& what) const {
  check_argument(point.allFinite(), what, " position must be finite");
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const Object& o = objects_[i];
    if (o.kind == Kind::kPlane) {
      const double signed_distance = o.n.dot(point - o.a);
      check_argument(signed_distance > 1e-9, what, " at (", point.transpose(),
                     ") mm is behind or on plane object ", i, " (signed distance ", signed_distance,
                     " mm; planes bound the solid behind their normal)");
    } else if (o.kind == Kind::kSphere) {
      check_argument((point - o.a).norm() > o.radius, what, " at (", point.transpose(),
                     ") mm is inside sphere object ", i);
    }
  }
  if (embree_ == nullptr || !committed_) return;
  // Probe rays: leaving a closed solid from inside meets back faces first.
  static const std::array<Eigen::Vector3d, 6> kProbes{
      Eigen::Vector3d(0.0, 0.0, 1.0),  Eigen::Vector3d(0.6, 0.1, 0.8),
      Eigen::Vector3d(-0.6, 0.2, 0.8), Eigen::Vector3d(0.1, 0.6, 0.8),
      Eigen::Vector3d(0.2, -0.6, 0.8), Eigen::Vector3d(0.3, 0.3, -0.9)};
  std::array<int, 2> votes{0, 0};  // {front, back} per mesh object hit first
  int inside_object = -1;
  for (const auto& probe : kProbes) {
    const std::optional<Hit> hit = intersect(point, probe.normalized(), 0.0);
    if (!hit) continue;
    const Kind kind = objects_[static_cast<std::size_t>(hit->object)].kind;
    if (kind != Kind::kMesh && kind != Kind::kInstanced) continue;
    ++votes[hit->front_face ? 0 : 1];
    if (!hit->front_face) inside_object = hit->object;
  }
  check_argument(votes[1] <= votes[0] || votes[1] < 2, what, " at (", point.transpose(),
                 ") mm is inside mesh object ", inside_object, " (", votes[1], " of ",
                 votes[0] + votes[1], " probe rays leave through back faces)");
}

}  // namespace onlinesurg::sim

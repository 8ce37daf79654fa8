#include "sim/ray_caster.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <string>

#include "pipeline/core/error.h"

namespace gridscan::sim {

struct RayCaster::Analytic {
  int object;
  Shape shape;  // never a mesh
  Eigen::Matrix3d world_to_object;
  Eigen::Vector3d origin;  // the object's origin in the world
  // A world-frame bounding sphere for culling; infinite radius when there is none.
  Eigen::Vector3d bound_centre;
  double bound_radius;
};

struct RayCaster::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<int> objects;  // Embree geometry id -> scene object index

  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  void check(const char* step) const {
    const RTCError error = rtcGetDeviceError(device);
    if (error != RTC_ERROR_NONE)
      throw Error(std::string("ray caster: Embree failed to ") + step + " (error " +
                  std::to_string(int(error)) + ")");
  }
};

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d facing(Eigen::Vector3d normal, const Eigen::Vector3d& direction) {
  normal.normalize();
  return normal.dot(direction) > 0 ? -normal : normal;
}

bool missesBound(const Eigen::Vector3d& centre, double radius, const Eigen::Vector3d& o,
                 const Eigen::Vector3d& d) {
  if (!std::isfinite(radius)) return false;
  const Eigen::Vector3d oc = centre - o;
  const double along = oc.dot(d) / d.squaredNorm();
  const Eigen::Vector3d closest = along > 0 ? Eigen::Vector3d(oc - along * d) : oc;
  return closest.squaredNorm() > radius * radius;
}

struct LocalHit {
  double t;
  Eigen::Vector3d normal;  // object frame
};

// The object's first surface crossing in (t_min, t_max) in its own frame.
std::optional<LocalHit> localHit(const Shape& shape, const Eigen::Vector3d& o,
                                 const Eigen::Vector3d& d, double t_min, double t_max) {
  if (const auto* plane = std::get_if<Plane>(&shape)) {
    const auto t = rayHit(*plane, o, d, t_min, t_max);
    if (!t) return std::nullopt;
    return LocalHit{*t, Eigen::Vector3d::UnitZ()};
  }
  if (const auto* solid = std::get_if<Solid>(&shape)) {
    const auto hit = rayHit(*solid, o, d, t_min, t_max);
    if (!hit) return std::nullopt;
    return LocalHit{hit->t, hit->normal};
  }
  const std::optional<Span> span = std::visit(
      [&](const auto& s) -> std::optional<Span> {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Sphere> || std::is_same_v<T, Cylinder> ||
                      std::is_same_v<T, Box>)
          return raySpan(s, o, d);
        else
          return std::nullopt;
      },
      shape);
  if (!span) return std::nullopt;
  if (span->t_in > t_min && span->t_in < t_max) return LocalHit{span->t_in, span->normal_in};
  if (span->t_in <= t_min && span->t_out > t_min && span->t_out < t_max)
    return LocalHit{span->t_out, -span->normal_out};  // seen from inside
  return std::nullopt;
}

}  // namespace

RayCaster::RayCaster(const Scene& scene) {
  for (int i = 0; i < int(scene.objects.size()); ++i) {
    const Object& object = scene.objects[std::size_t(i)];
    const std::string what = "scene \"" + scene.name + "\": object \"" + object.name + "\"";
    validateAlbedo(object.albedo, what.c_str());
    if (!object.pose.isRigid()) throw Error(what + ": its pose is not a rigid transform");
    const auto* mesh = std::get_if<std::shared_ptr<const TriangleMesh>>(&object.shape);
    if (!mesh) {
      Analytic a{i,
                 object.shape,
                 object.pose.rotation.transpose(),
                 object.pose.translation,
                 object.pose.translation,
                 kInf};
      if (const auto* solid = std::get_if<Solid>(&object.shape)) {
        const auto [centre, radius] = boundingSphere(*solid);
        a.bound_centre = object.pose * centre;
        a.bound_radius = radius;
      }
      analytic_.push_back(std::move(a));
      continue;
    }
    if (!*mesh || (*mesh)->triangles.empty()) throw Error(what + ": the mesh has no triangles");
    for (const auto& tri : (*mesh)->triangles)
      for (std::uint32_t index : tri)
        if (index >= (*mesh)->vertices.size())
          throw Error(what + ": a triangle refers to vertex " + std::to_string(index) + " of " +
                      std::to_string((*mesh)->vertices.size()));
    if (!embree_) {
      embree_ = std::make_unique<Embree>();
      embree_->device = rtcNewDevice(nullptr);
      if (!embree_->device) throw Error("ray caster: Embree could not create a device");
      embree_->scene = rtcNewScene(embree_->device);
      embree_->check("create a scene");
    }
    const TriangleMesh& m = **mesh;
    RTCGeometry geometry = rtcNewGeometry(embree_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // One spare vertex: Embree may read 16 bytes from the last 12-byte vertex.
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), m.vertices.size() + 1));
    auto* indices = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(std::uint32_t), m.triangles.size()));
    if (!vertices || !indices) {
      rtcReleaseGeometry(geometry);
      embree_->check("allocate a mesh");
      throw Error("ray caster: Embree could not allocate a mesh");
    }
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Eigen::Vector3f w = (object.pose * m.vertices[v].cast<double>()).cast<float>();
      vertices[3 * v] = w.x(), vertices[3 * v + 1] = w.y(), vertices[3 * v + 2] = w.z();
    }
    vertices[3 * m.vertices.size()] = vertices[3 * m.vertices.size() + 1] =
        vertices[3 * m.vertices.size() + 2] = 0;
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) indices[3 * t + std::size_t(k)] = m.triangles[t][std::size_t(k)];
    rtcCommitGeometry(geometry);
    const unsigned id = rtcAttachGeometry(embree_->scene, geometry);
    rtcReleaseGeometry(geometry);
    if (embree_->objects.size() <= id) embree_->objects.resize(id + 1, -1);
    embree_->objects[id] = i;
  }
  if (embree_) {
    rtcCommitScene(embree_->scene);
    embree_->check("build the mesh BVH");
  }
}

RayCaster::~RayCaster() = default;

std::optional<RayCaster::Hit> RayCaster::nearest(const Eigen::Vector3d& origin,
                                                 const Eigen::Vector3d& direction, double t_min,
                                                 double t_max) const {
  std::optional<Hit> best;
  for (const Analytic& a : analytic_) {
    if (missesBound(a.bound_centre, a.bound_radius, origin, direction)) continue;
    const Eigen::Vector3d o = a.world_to_object * (origin - a.origin);
    const Eigen::Vector3d d = a.world_to_object * direction;
    const auto hit = localHit(a.shape, o, d, t_min, best ? best->t : t_max);
    if (hit)
      best = Hit{hit->t, facing(a.world_to_object.transpose() * hit->normal, direction), a.object};
  }
  if (embree_) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = float(origin.x()), rh.ray.org_y = float(origin.y());
    rh.ray.org_z = float(origin.z());
    rh.ray.dir_x = float(direction.x()), rh.ray.dir_y = float(direction.y());
    rh.ray.dir_z = float(direction.z());
    rh.ray.tnear = float(t_min);
    rh.ray.tfar = float(best ? best->t : std::min(t_max, 1e30));
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(embree_->scene, &context, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
      best = Hit{rh.ray.tfar, facing({rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z}, direction),
                 embree_->objects[rh.hit.geomID]};
  }
  return best;
}

bool RayCaster::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                         double t_min, double t_max) const {
  for (const Analytic& a : analytic_) {
    if (missesBound(a.bound_centre, a.bound_radius, origin, direction)) continue;
    const Eigen::Vector3d o = a.world_to_object * (origin - a.origin);
    const Eigen::Vector3d d = a.world_to_object * direction;
    if (localHit(a.shape, o, d, t_min, t_max)) return true;
  }
  if (!embree_) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray{};
  ray.org_x = float(origin.x()), ray.org_y = float(origin.y()), ray.org_z = float(origin.z());
  ray.dir_x = float(direction.x()), ray.dir_y = float(direction.y());
  ray.dir_z = float(direction.z());
  ray.tnear = float(t_min);
  ray.tfar = float(std::min(t_max, 1e30));
  ray.mask = ~0u;
  rtcOccluded1(embree_->scene, &context, &ray);
  return ray.tfar < 0;
}

}  // namespace gridscan::sim

// Normals (paper 4.2) against analytic surfaces rendered exactly through the default camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "pipeline/core/error.h"
#include "pipeline/core/representations.h"
#include "pipeline/geometry/normals.h"
#include "pipeline/geometry/triangulate.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"

namespace gridscan {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

double degreesBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / kPi;
}

// A patch whose depth along each ray (x, y, 1) of `camera` is depth_along(x, y) (NaN = miss).
DepthPatch render(const std::shared_ptr<const CameraModel>& camera,
                  const std::function<double(double, double)>& depth_along) {
  DepthPatch patch(camera);
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u)
      patch.depth()(u, v) = float(depth_along(camera->rayX()(u, v), camera->rayY()(u, v)));
  return patch;
}

// The worst angle between computed and true normals over the pixels `use` accepts, which must be
// valid; and the count.
struct Errors {
  double worst = 0;
  std::size_t count = 0;
};

Errors compare(const DepthPatch& patch, const NormalMap& normals,
               const std::function<bool(int, int)>& use,
               const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& truth) {
  Errors e;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      if (!use(u, v)) continue;
      EXPECT_TRUE(normals.valid(u, v)) << u << "," << v;
      if (!normals.valid(u, v)) continue;
      const Eigen::Vector3d n = normals(u, v).cast<double>();
      EXPECT_NEAR(n.norm(), 1.0, 1e-5);
      e.worst = std::max(e.worst, degreesBetween(n, truth(patch.point(u, v).cast<double>())));
      ++e.count;
    }
  return e;
}

// True when every pixel within `margin` of (u, v) is valid and on the surface: away from
// silhouettes and from the patch border.
bool interior(const DepthPatch& patch, int u, int v, int margin,
              const std::function<bool(int, int)>& on_surface) {
  for (int dv = -margin; dv <= margin; ++dv)
    for (int du = -margin; du <= margin; ++du)
      if (!patch.depth().contains(u + du, v + dv) || !patch.valid(u + du, v + dv) ||
          !on_surface(u + du, v + dv))
        return false;
  return true;
}

class Normals : public ::testing::Test {
 protected:
  std::shared_ptr<const CameraModel> camera = CameraModel::shared(sim::defaultCameraIntrinsics());
};

TEST_F(Normals, TiltedPlaneEverywhereIncludingTheBorderWithOneSidedDifferences) {
  // A plane through (0, 0, 400) tilted 35 degrees about x and 20 about y.
  const Eigen::Vector3d n =
      (Eigen::AngleAxisd(35 * kPi / 180, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(20 * kPi / 180, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0, 0, -1))
          .normalized();
  const Eigen::Vector3d p0(0, 0, 400);
  const DepthPatch patch = render(
      camera, [&](double x, double y) { return n.dot(p0) / n.dot(Eigen::Vector3d(x, y, 1)); });
  const NormalMap normals = pointNormals(patch);
  const Errors e = compare(
      patch, normals, [](int, int) { return true; }, [&](const Eigen::Vector3d&) { return n; });
  std::printf("tilted plane: worst normal error %.5f degrees over %zu pixels\n", e.worst, e.count);
  EXPECT_EQ(e.count, patch.depth().size());
  EXPECT_LT(e.worst, 0.1);
}

TEST_F(Normals, SphereAwayFromTheSilhouette) {
  const sim::SphereOnPlane scene;
  const DepthPatch patch = sim::renderDepth(scene, camera);
  const NormalMap normals = pointNormals(patch);
  auto on_sphere = [&](int u, int v) { return patch.depth()(u, v) < float(scene.plane_z); };
  // Interior pixels of the sphere seen at less than 75 degrees of incidence.
  auto use = [&](int u, int v) {
    if (!interior(patch, u, v, 2, on_sphere)) return false;
    const Eigen::Vector3d p = patch.point(u, v).cast<double>();
    return degreesBetween(-p, scene.normalAt(p)) < 75;
  };
  const Errors e =
      compare(patch, normals, use, [&](const Eigen::Vector3d& p) { return scene.normalAt(p); });
  std::printf("sphere: worst normal error %.5f degrees over %zu pixels\n", e.worst, e.count);
  EXPECT_GT(e.count, 100000u);
  EXPECT_LT(e.worst, 0.1);

  // The plane around it, including the pixels next to the sphere's shadow edge (one-sided there).
  auto on_plane = [&](int u, int v) { return patch.depth()(u, v) == float(scene.plane_z); };
  const Errors plane = compare(
      patch, normals, [&](int u, int v) { return patch.valid(u, v) && on_plane(u, v); },
      [](const Eigen::Vector3d&) { return Eigen::Vector3d(0, 0, -1); });
  std::printf("plane behind it: worst normal error %.5f degrees over %zu pixels\n", plane.worst,
              plane.count);
  EXPECT_LT(plane.worst, 0.1);
}

TEST_F(Normals, CylinderAwayFromTheSilhouette) {
  // Axis along y through (0, 0, 420), radius 50; front intersection of t * (x, y, 1).
  const double zc = 420, radius = 50;
  const DepthPatch patch = render(camera, [&](double x, double) {
    const double a = x * x + 1, b = -2 * zc, c = zc * zc - radius * radius;
    const double disc = b * b - 4 * a * c;
    return disc < 0 ? std::numeric_limits<double>::quiet_NaN() : (-b - std::sqrt(disc)) / (2 * a);
  });
  auto truth = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(p.x(), 0, p.z() - zc).normalized();
  };
  const NormalMap normals = pointNormals(patch);
  auto use = [&](int u, int v) {
    if (!interior(patch, u, v, 2, [](int, int) { return true; })) return false;
    const Eigen::Vector3d p = patch.point(u, v).cast<double>();
    return degreesBetween(-p, truth(p)) < 75;
  };
  const Errors e = compare(patch, normals, use, truth);
  std::printf("cylinder: worst normal error %.5f degrees over %zu pixels\n", e.worst, e.count);
  EXPECT_GT(e.count, 300000u);
  EXPECT_LT(e.worst, 0.1);
}

// A 4x3 patch of a small undistorted camera.
DepthPatch small(const std::vector<float>& depth, int w, int h) {
  CameraIntrinsics c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 1000;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  Grid<float> g(w, h);
  std::copy(depth.begin(), depth.end(), g.data());
  return DepthPatch(CameraModel::shared(c), std::move(g));
}

TEST(NormalsRules, NoDifferenceIsTakenAcrossADepthJump) {
  // Two fronto-parallel planes, 100 and 150 mm: a step between columns 1 and 2. Each side must see
  // its own plane, one-sided at the step, exactly (0, 0, -1).
  const std::vector<float> depth = {100, 100, 150, 150, 100, 100, 150, 150, 100, 100, 150, 150};
  const DepthPatch patch = small(depth, 4, 3);
  const NormalMap normals = pointNormals(patch);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 4; ++u) {
      ASSERT_TRUE(normals.valid(u, v)) << u << "," << v;
      EXPECT_LT(degreesBetween(normals(u, v).cast<double>(), {0, 0, -1}), 1e-4) << u << "," << v;
    }
}

TEST(NormalsRules, NaNWhereARowOrAColumnHasNoConnectedNeighbour) {
  // A lone point, a horizontal pair and a vertical pair: none has both tangents.
  const std::vector<float> depth = {100,  kNaN, 100,  100,   // lone (0,0); pair (2,0)-(3,0)
                                    kNaN, kNaN, kNaN, kNaN,  //
                                    100,  kNaN, kNaN, kNaN,  // (0,2)-(0,3) vertical pair
                                    100,  kNaN, kNaN, 300};  // (3,3) alone
  const NormalMap normals = pointNormals(small(depth, 4, 4));
  for (int v = 0; v < 4; ++v)
    for (int u = 0; u < 4; ++u) EXPECT_FALSE(normals.valid(u, v)) << u << "," << v;
  // An L of three points has both tangents at its corner only.
  const std::vector<float> corner = {100, 100, kNaN, 100, kNaN, kNaN};
  const NormalMap l = pointNormals(small(corner, 3, 2));
  EXPECT_TRUE(l.valid(0, 0));
  EXPECT_FALSE(l.valid(1, 0));
  EXPECT_FALSE(l.valid(0, 1));
}

TEST(NormalsRules, NormalsFaceTheCameraAndOptionsAreChecked) {
  const std::vector<float> depth = {100, 101, 102, 100, 101, 102, 100, 101, 102};
  const DepthPatch patch = small(depth, 3, 3);  // slope 1 mm per 0.1 mm footprint: too steep
  EXPECT_FALSE(pointNormals(patch).valid(1, 1));
  const NormalMap steep = pointNormals(patch, {20.0f});
  ASSERT_TRUE(steep.valid(1, 1));
  EXPECT_LT(steep(1, 1).cast<double>().dot(patch.point(1, 1).cast<double>()), 0);
  EXPECT_THROW(pointNormals(patch, {-1.0f}), Error);
  EXPECT_THROW(pointNormals(patch, {}, -1), Error);
}

TEST_F(Normals, ReferencePathsAndTriangleNormalsAgree) {
  const sim::SphereOnPlane scene;
  const DepthPatch patch = sim::renderDepth(scene, camera);
  const NormalMap fast = pointNormals(patch);
  NormalMap reused = pointNormals(patch);
  reused.x.fill(0);
  pointNormals(patch, reused);
  const NormalMap reference[] = {reused,
                                 pointNormals(patch, {}, 2),
                                 pointNormals<DepthPatch>(patch),
                                 pointNormals(PointArray(patch)),
                                 pointNormals(PointerArray(patch)),
                                 pointNormals(DepthArray(patch))};
  for (const NormalMap& other : reference) {
    double worst = 0;
    for (std::size_t i = 0; i < fast.x.size(); ++i) {
      ASSERT_EQ(std::isnan(fast.x[i]), std::isnan(other.x[i])) << i;
      if (std::isnan(fast.x[i])) continue;
      worst = std::max({worst, double(std::abs(fast.x[i] - other.x[i])),
                        double(std::abs(fast.y[i] - other.y[i])),
                        double(std::abs(fast.z[i] - other.z[i]))});
    }
    EXPECT_LT(worst, 5e-4);  // float rounding of ray * depth, differently ordered
  }

  // Triangle normals: unit, facing the camera, and where the sphere is seen at less than 45 degrees
  // within 0.1 degree of the true normal at the centroid (a flat triangle's normal is the sphere's
  // at its circumcentre, up to 0.03 mm from the centroid here, which turns it by up to 0.05
  // degree).
  const CellMesh cells = triangulate(patch);
  const GridMesh mesh = expand(cells);
  const std::vector<Eigen::Vector3f> tri = triangleNormals(patch, cells);
  ASSERT_EQ(tri.size(), mesh.triangles.size());
  const std::vector<Eigen::Vector3f> tri_reference = triangleNormals(PointArray(patch), mesh);
  double worst = 0, worst_reference = 0;
  for (std::size_t k = 0; k < tri.size(); ++k) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const std::uint32_t i : mesh.triangles[k])
      centroid += patch.point(int(i % 1280), int(i / 1280)).cast<double>() / 3;
    const Eigen::Vector3d n = tri[k].cast<double>();
    ASSERT_NEAR(n.norm(), 1.0, 1e-5);
    ASSERT_LT(n.dot(centroid), 0);
    worst_reference = std::max(worst_reference, degreesBetween(n, tri_reference[k].cast<double>()));
    const Eigen::Vector3d truth = scene.normalAt(centroid);
    if (degreesBetween(-centroid, truth) < 45) worst = std::max(worst, degreesBetween(n, truth));
  }
  std::printf("triangle normals: worst error %.5f degrees (incidence < 45 degrees)\n", worst);
  EXPECT_LT(worst, 0.1);
  EXPECT_LT(worst_reference, 1e-3);
  EXPECT_THROW(triangleNormals(patch, CellMesh{10, 10, CellMesh::Codes(81, 0)}), Error);
  EXPECT_THROW(triangleNormals(PointArray(patch), GridMesh{10, 10, {}}), Error);
  CellMesh bad = cells;
  bad.codes[0] = 9;
  EXPECT_THROW(triangleNormals(patch, bad), Error);
}

}  // namespace
}  // namespace gridscan

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "pipeline/core/error.h"
#include "sim/scene/named_scenes.h"
#include "sim/sphere_on_plane.h"
#include "sim/view_renderer.h"
#include "tests/support/error_text.h"

namespace gridscan::sim {
namespace {

using gridscan::testing::errorOf;

// The default camera at a quarter of its resolution, so the tests cast fewer rays.
CameraIntrinsics smallCamera() {
  CameraIntrinsics c = defaultCameraIntrinsics();
  c.width /= 4, c.height /= 4;
  c.fx /= 4, c.fy /= 4;
  c.cx = (c.cx + 0.5) / 4 - 0.5, c.cy = (c.cy + 0.5) / 4 - 0.5;
  return c;
}

RigSpec noiselessRig() {
  RigSpec rig;
  rig.camera.shot_noise = false;
  rig.camera.read_noise_e = 0;
  return rig;
}

template <typename Pixel>
Grid<Pixel> as(FrameImage frame) {
  return std::get<Grid<Pixel>>(std::move(frame));
}

// The radiometry of docs/simulator.md, written out again: the mean DN before rounding.
double expectedDn(const RigSpec& rig, double light, double albedo, double cos_theta,
                  double distance) {
  const double ref = rig.projector.reference_distance_mm;
  double e = rig.camera.exposure_us * (rig.projector.brightness_e_per_us * light * albedo *
                                           cos_theta * (ref / distance) * (ref / distance) +
                                       rig.ambient_e_per_us * albedo);
  e = std::min(e, rig.camera.full_well_e);
  const double max_dn = (1 << rig.camera.bit_depth) - 1;
  return std::clamp(e * rig.camera.gain * max_dn / rig.camera.full_well_e, 0.0, max_dn);
}

double lightCurve(const RigSpec& rig, double drive) {
  return rig.projector.black_level + rig.projector.contrast * std::pow(drive, rig.projector.gamma);
}

struct PlanePoint {
  Eigen::Vector3d point;  // camera frame
  double cos_theta, distance;
  Eigen::Vector2d projector;
};

// Where pixel (u, v)'s ray meets the plane through (0, 0, 400) with camera-frame normal n.
PlanePoint onPlane(const RigSpec& rig, const CameraModel& camera, int u, int v,
                   const Eigen::Vector3d& n) {
  const Eigen::Vector3d ray = camera.ray(u, v).cast<double>();
  const Eigen::Vector3d point = ray * (n.dot(Eigen::Vector3d(0, 0, 400)) / n.dot(ray));
  const Eigen::Vector3d projector_centre = rig.camera_to_projector.inverse().translation;
  const Eigen::Vector3d to_projector = projector_centre - point;
  const Eigen::Vector3d facing = n.dot(ray) < 0 ? n : -n;
  return {point, facing.dot(to_projector.normalized()), to_projector.norm(),
          rig.model().projector.project(rig.camera_to_projector * point)};
}

TEST(ViewRenderer, PlaneIntensitiesMatchTheAnalyticFormulaToQuantisation) {
  RigSpec rig = noiselessRig();
  rig.camera.intrinsics = smallCamera();
  rig.projector.blur_sigma_px = 0;  // the staircase of projector pixels, exactly
  const auto camera = CameraModel::shared(rig.camera.intrinsics);
  const PatternSequence seq = PatternSequence::parse("gray:steps=4;periods=16;orient=vh;bits=10");
  for (const char* spec : {"plane:albedo=0.6", "plane:albedo=0.6;tilt=20,-15"}) {
    const Scene scene = namedScene(spec);
    const ViewRenderer renderer(rig, scene, 0);
    const Eigen::Vector3d n = scene.objects[0].pose.rotation.col(2);
    int checked = 0;
    for (const int k : {0, 3, 7, 8, 9, 10, 11, 12, 20, 21}) {
      const Image8 image = as<std::uint8_t>(renderer.render(seq, k, 0));
      const bool along_u = seq.info(k).axis == PatternAxis::kU;
      for (int v = 0; v < camera->height(); v += 3)
        for (int u = 0; u < camera->width(); u += 3) {
          ASSERT_TRUE(renderer.truth().valid(u, v)) << spec << " " << u << "," << v;
          const PlanePoint p = onPlane(rig, *camera, u, v, n);
          const double c = along_u ? p.projector.x() : p.projector.y();
          // The table ramps between projector pixels over its last 1/16 pixel; skip those.
          const double within = c + 0.5 - std::floor(c + 0.5);
          if (within < 1e-4 || within > 1 - 1.0 / 16 - 1e-4) continue;
          const int j = int(std::floor(c + 0.5));
          const int level = seq.level(k, j, j);
          const double dn =
              expectedDn(rig, lightCurve(rig, level / 1023.0), 0.6, p.cos_theta, p.distance);
          EXPECT_NEAR(image(u, v), dn, 0.5 + 2e-3) << spec << " k " << k << " at " << u << "," << v;
          ++checked;
        }
    }
    EXPECT_GT(checked, 40000);
  }
}

TEST(ViewRenderer, NoiseHasTheMeanAndVarianceOfTheModel) {
  RigSpec rig;
  rig.camera.intrinsics = smallCamera();
  rig.camera.bit_depth = 12;
  const auto camera = CameraModel::shared(rig.camera.intrinsics);
  const ViewRenderer renderer(rig, namedScene("plane:albedo=0.7;tilt=10,5"), 0);
  const Eigen::Vector3d n = namedScene("plane:tilt=10,5").objects[0].pose.rotation.col(2);
  const double max_dn = 4095, k = rig.camera.gain * max_dn / rig.camera.full_well_e;
  const double light = lightCurve(rig, 0.6);
  double sum = 0, sum2 = 0;
  long count = 0;
  for (const std::uint64_t seed : {11u, 12u, 13u, 14u}) {
    const Image16 image = as<std::uint16_t>(renderer.renderFlat(0.6, seed));
    for (int v = 0; v < camera->height(); ++v)
      for (int u = 0; u < camera->width(); ++u) {
        const PlanePoint p = onPlane(rig, *camera, u, v, n);
        const double mean = expectedDn(rig, light, 0.7, p.cos_theta, p.distance);
        const double var_e = mean / k + rig.camera.read_noise_e * rig.camera.read_noise_e;
        ASSERT_LT(mean + 6 * std::sqrt(var_e) * k, max_dn);  // no clipping in this test
        const double z = (image(u, v) - mean) / std::sqrt(var_e * k * k + 1.0 / 12);
        sum += z, sum2 += z * z, ++count;
      }
  }
  EXPECT_NEAR(sum / count, 0, 0.01);
  EXPECT_NEAR(sum2 / count, 1, 0.01);
}

TEST(ViewRenderer, NoiseIsReproduciblePerSeedAndPattern) {
  RigSpec rig;
  rig.camera.intrinsics = smallCamera();
  const ViewRenderer renderer(rig, namedScene("plane"), 0);
  const PatternSequence seq;
  const Image8 a = as<std::uint8_t>(renderer.render(seq, 2, 5));
  const Image8 b = as<std::uint8_t>(renderer.render(seq, 2, 5));
  const Image8 other_seed = as<std::uint8_t>(renderer.render(seq, 2, 6));
  Image8 into(a.width(), a.height());
  renderer.render(seq, 2, 5, into.view());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.bytes()), 0);
  EXPECT_EQ(std::memcmp(a.data(), into.data(), a.bytes()), 0);
  EXPECT_NE(std::memcmp(a.data(), other_seed.data(), a.bytes()), 0);
}

// Whether the segment from `point` to `to` passes within `radius` of `centre`, and by how much.
double clearance(const Eigen::Vector3d& point, const Eigen::Vector3d& to,
                 const Eigen::Vector3d& centre, double radius) {
  const Eigen::Vector3d d = to - point;
  const double s = std::clamp((centre - point).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (point + s * d - centre).norm() - radius;
}

TEST(ViewRenderer, SphereOnPlaneDepthShadowsAndProjectorCoordinatesAreExact) {
  const RigSpec rig = noiselessRig();
  const SphereOnPlane geometry;
  const ViewRenderer renderer(rig, namedScene("sphere-on-plane"), 0);
  const ViewTruth& truth = renderer.truth();
  const CameraModel& camera = truth.depth.camera();
  const RigModel model = rig.model();
  const Eigen::Vector3d projector_centre = rig.camera_to_projector.inverse().translation;
  const PatternSequence seq;
  const Image8 dark = as<std::uint8_t>(renderer.render(seq, 0, 0));
  const Image8 shifted = as<std::uint8_t>(renderer.render(seq, 2, 0));
  int shadowed = 0, self_shadowed = 0, valid = 0;
  for (int v = 0; v < camera.height(); ++v)
    for (int u = 0; u < camera.width(); ++u) {
      const Eigen::Vector3f ray = camera.ray(u, v);
      const double expected = geometry.depthAlong(ray.x(), ray.y());
      const PixelState state = truth.state(u, v);
      if (std::isnan(expected)) {
        EXPECT_EQ(state, PixelState::kNoSurface) << u << "," << v;
        continue;
      }
      ASSERT_NE(state, PixelState::kNoSurface) << u << "," << v;
      const Eigen::Vector3d point = ray.cast<double>() * expected;
      const bool on_plane = expected == geometry.plane_z;
      const Eigen::Vector3d normal =
          on_plane ? Eigen::Vector3d(0, 0, -1)
                   : Eigen::Vector3d((point - geometry.sphere_centre).normalized());
      const double facing = normal.dot((projector_centre - point).normalized());
      const double gap =
          clearance(point, projector_centre, geometry.sphere_centre, geometry.sphere_radius);
      // Skip the shadow's edges: the renderer's shadow ray leaves the surface by 2e-5 of the depth.
      if (std::abs(facing) < 1e-6 || (on_plane && std::abs(gap) < 0.02)) continue;
      const bool lit = facing > 0 && !(on_plane && gap < 0);
      if (!lit) {
        EXPECT_EQ(state, PixelState::kUnlit) << u << "," << v;
        EXPECT_TRUE(std::isnan(truth.depth.depth()(u, v)));
        EXPECT_EQ(dark(u, v), shifted(u, v)) << "a shadowed pixel sees only ambient light";
        (on_plane ? shadowed : self_shadowed)++;
        continue;
      }
      ASSERT_EQ(state, PixelState::kValid) << u << "," << v;
      ++valid;
      EXPECT_NEAR(truth.depth.depth()(u, v), expected, 2e-5 * expected) << u << "," << v;
      const Eigen::Vector2d p = model.projector.project(rig.camera_to_projector * point);
      EXPECT_NEAR(truth.projector_u(u, v), p.x(), 2e-3);
      EXPECT_NEAR(truth.projector_v(u, v), p.y(), 2e-3);
      const auto& n = truth.normal(u, v);
      EXPECT_NEAR((Eigen::Vector3d(n[0], n[1], n[2]) - normal).norm(), 0, 1e-5);
    }
  EXPECT_GT(shadowed, 10000);       // the sphere's shadow on the plane, left of it
  EXPECT_GT(self_shadowed, 10000);  // the sphere's side turned from the projector
  EXPECT_GT(valid, 500000);
}

TEST(ViewRenderer, TriangleMeshMatchesTheAnalyticPlane) {
  RigSpec rig = noiselessRig();
  rig.camera.intrinsics = smallCamera();
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{-200, -200, 0}, {200, -200, 0}, {200, 200, 0}, {-200, 200, 0}};
  mesh->triangles = {{{0, 1, 2}}, {{0, 2, 3}}};
  Scene analytic = namedScene("plane:tilt=15,25");
  Scene meshed = analytic;
  meshed.objects[0].shape = std::shared_ptr<const TriangleMesh>(mesh);
  const ViewRenderer a(rig, analytic, 0), b(rig, meshed, 0);
  const PatternSequence seq;
  const Image8 ia = as<std::uint8_t>(a.render(seq, 1, 0)),
               ib = as<std::uint8_t>(b.render(seq, 1, 0));
  int differ = 0;
  for (int v = 0; v < ia.height(); ++v)
    for (int u = 0; u < ia.width(); ++u) {
      ASSERT_EQ(a.truth().state(u, v), b.truth().state(u, v));
      EXPECT_NEAR(a.truth().depth.depth()(u, v), b.truth().depth.depth()(u, v), 1e-3);
      differ += std::abs(int(ia(u, v)) - int(ib(u, v))) > 1;
    }
  EXPECT_EQ(differ, 0);
}

TEST(ViewRenderer, PartViewHasShadowsOcclusionAndConsistentTruth) {
  RigSpec rig = noiselessRig();
  rig.camera.intrinsics = smallCamera();
  const Scene part = namedScene("part");
  const ViewRenderer renderer(rig, part, 3);
  const ViewTruth& truth = renderer.truth();
  const CameraModel& camera = truth.depth.camera();
  long counts[3] = {0, 0, 0};
  for (int v = 0; v < camera.height(); ++v)
    for (int u = 0; u < camera.width(); ++u) {
      ++counts[int(truth.state(u, v))];
      if (!truth.valid(u, v)) {
        EXPECT_TRUE(std::isnan(truth.depth.depth()(u, v)));
        continue;
      }
      const auto& n = truth.normal(u, v);
      const Eigen::Vector3d normal(n[0], n[1], n[2]);
      EXPECT_NEAR(normal.norm(), 1, 1e-5);
      EXPECT_LT(normal.dot(camera.ray(u, v).cast<double>()), 0) << "faces the camera";
      const double depth = truth.depth.depth()(u, v);
      EXPECT_GT(depth, 250);
      EXPECT_LT(depth, 600);
    }
  const double pixels = double(camera.width()) * camera.height();
  EXPECT_EQ(counts[int(PixelState::kNoSurface)], 0);  // the table fills the view
  EXPECT_GT(counts[int(PixelState::kUnlit)] / pixels, 0.02);
  EXPECT_GT(counts[int(PixelState::kValid)] / pixels, 0.5);
  EXPECT_EQ(truth.depth.pose().translation, part.view(3).translation);
}

TEST(ViewRenderer, SaturatesAndQuantisesToTwelveBits) {
  RigSpec rig = noiselessRig();
  rig.camera.intrinsics = smallCamera();
  rig.camera.bit_depth = 12;
  rig.camera.exposure_us = 1e6;
  const ViewRenderer renderer(rig, namedScene("plane"), 0);
  const Image16 white = as<std::uint16_t>(renderer.renderFlat(1, 0));
  for (std::size_t i = 0; i < white.size(); ++i) ASSERT_EQ(white[i], 4095);
}

TEST(ViewRenderer, BadRequestsThrowClearErrors) {
  RigSpec rig;
  rig.camera.intrinsics = smallCamera();
  const Scene scene = namedScene("plane");
  const ViewRenderer renderer(rig, scene, 0);
  const PatternSequence small = PatternSequence::parse("het:size=320x240");
  EXPECT_NE(errorOf([&] {
              renderer.render(small, 0, 0);
            }).find("is for a 320x240 projector, the rig's is 912x1140"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              renderer.render(PatternSequence(), 12, 0);
            }).find("pattern index 12 is outside 0..11"),
            std::string::npos);
  Image16 wide(rig.camera.intrinsics.width, rig.camera.intrinsics.height);
  EXPECT_NE(errorOf([&] {
              renderer.render(PatternSequence(), 0, 0, wide.view());
            }).find("the camera has 8 bits, so it renders into 8-bit pixels, not 16-bit ones"),
            std::string::npos);
  Image8 tiny(10, 10);
  EXPECT_NE(errorOf([&] {
              renderer.render(PatternSequence(), 0, 0, tiny.view());
            }).find("the output is 10x10"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { renderer.renderFlat(1.5, 0); }).find("flat drive 1.5 is outside 0..1"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { ViewRenderer(rig, scene, 1); }).find("view 1 is outside 0..0"),
            std::string::npos);
  RigSpec other = rig;
  other.projector.intrinsics.cx += 1;
  ViewRenderer changed(rig, scene, 0);
  EXPECT_NE(errorOf([&] { changed.setShading(other); }).find("setShading needs the rig"),
            std::string::npos);
  RigSpec bad = rig;
  bad.camera.bit_depth = 16;
  EXPECT_NE(errorOf([&] { ViewRenderer(bad, scene, 0); }).find("camera.bit_depth = 16"),
            std::string::npos);
}

TEST(ViewRenderer, SetShadingChangesExposureWithoutCasting) {
  RigSpec rig = noiselessRig();
  rig.camera.intrinsics = smallCamera();
  ViewRenderer renderer(rig, namedScene("plane"), 0);
  const Image8 before = as<std::uint8_t>(renderer.renderFlat(0.5, 0));
  RigSpec brighter = rig;
  brighter.camera.exposure_us *= 2;
  renderer.setShading(brighter);
  const Image8 after = as<std::uint8_t>(renderer.renderFlat(0.5, 0));
  const std::size_t centre = before.size() / 2 + before.width() / 2;
  EXPECT_NEAR(after[centre], 2.0 * before[centre], 1.0);
  EXPECT_EQ(renderer.rig().camera.exposure_us, brighter.camera.exposure_us);
}

}  // namespace
}  // namespace gridscan::sim

// Bench suite `memory`: the bytes each grid structure allocates for one 1280x1024 patch, beside the
// paper's Table 2. Every allocation in this process passes through the counting operator new below,
// so the numbers are what the structures really hold, not sizeof arithmetic.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>
#include <vector>

#include "bench/report.h"
#include "pipeline/core/representations.h"
#include "pipeline/io/depth_u16.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"

namespace {

// Live bytes requested through operator new. Each block carries its size in a 64-byte prefix so
// that every form of delete, sized or not, aligned or not, can subtract it.
std::size_t g_live_bytes = 0;
constexpr std::size_t kPrefix = 64;

void* countedAlloc(std::size_t size, std::size_t align) {
  if (align > kPrefix) throw std::bad_alloc();
  const std::size_t total = (kPrefix + size + kPrefix - 1) / kPrefix * kPrefix;
  auto* base = static_cast<unsigned char*>(std::aligned_alloc(kPrefix, total));
  if (!base) throw std::bad_alloc();
  *reinterpret_cast<std::size_t*>(base) = size;
  g_live_bytes += size;
  return base + kPrefix;
}

void countedFree(void* p) noexcept {
  if (!p) return;
  auto* base = static_cast<unsigned char*>(p) - kPrefix;
  g_live_bytes -= *reinterpret_cast<std::size_t*>(base);
  std::free(base);
}

}  // namespace

void* operator new(std::size_t n) {
  return countedAlloc(n, alignof(std::max_align_t));
}
void* operator new[](std::size_t n) {
  return countedAlloc(n, alignof(std::max_align_t));
}
void* operator new(std::size_t n, std::align_val_t a) {
  return countedAlloc(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return countedAlloc(n, std::size_t(a));
}
void operator delete(void* p) noexcept {
  countedFree(p);
}
void operator delete[](void* p) noexcept {
  countedFree(p);
}
void operator delete(void* p, std::size_t) noexcept {
  countedFree(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  countedFree(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  countedFree(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  countedFree(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  countedFree(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  countedFree(p);
}

namespace gridscan::bench {
namespace {

// Bytes that `make` leaves allocated in the object it returns (the object is kept alive while
// counting, then released).
template <typename Make>
std::size_t heldBytes(Make make) {
  const std::size_t before = g_live_bytes;
  auto object = make();
  const std::size_t held = g_live_bytes - before + sizeof(object);
  return held;
}

// A sphere-on-plane scene whose acquisition ratio is `target`, by bisecting the plane's size.
DepthPatch patchAtRatio(const std::shared_ptr<const CameraModel>& camera, double target) {
  sim::SphereOnPlane scene;
  double lo = 0.0, hi = 3.0;  // plane scale; at 3 the plane fills the image
  const double w = scene.plane_half_width, h = scene.plane_half_height;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    scene.plane_half_width = w * mid;
    scene.plane_half_height = h * mid;
    (sim::renderDepth(scene, camera).acquisitionRatio() < target ? lo : hi) = mid;
  }
  scene.plane_half_width = w * hi;
  scene.plane_half_height = h * hi;
  return sim::renderDepth(scene, camera);
}

struct Structure {
  const char* name;
  double paper_e1;   // paper Table 2, bytes per point at e = 1.0 (a point = a sensor pixel)
  double paper_e35;  // and at e = 0.35
  const char* paper_name;
  std::function<std::size_t(const DepthPatch&)> bytes;
};

}  // namespace

int run(const char* out_path) {
  const auto camera = CameraModel::shared(sim::defaultCameraIntrinsics());
  const double pixels = double(camera->width()) * camera->height();

  const std::vector<Structure> structures = {
      {"point_array", 24, 24, "paper point array",
       [](const DepthPatch& p) { return heldBytes([&] { return PointArray(p); }); }},
      {"pointer_array", 28, 12.4, "paper pointer array",
       [](const DepthPatch& p) { return heldBytes([&] { return PointerArray(p); }); }},
      {"depth_array_double", 8, 8, "paper depth array",
       [](const DepthPatch& p) { return heldBytes([&] { return DepthArray(p); }); }},
      {"cloud_of_points", 24, 8.4, "paper cloud of points",
       [](const DepthPatch& p) {
         return heldBytes([&] {
           std::vector<std::array<double, 3>> cloud;
           cloud.reserve(p.validCount());
           for (int v = 0; v < p.height(); ++v)
             for (int u = 0; u < p.width(); ++u)
               if (p.valid(u, v)) {
                 const Eigen::Vector3d q = p.point(u, v).cast<double>();
                 cloud.push_back({q.x(), q.y(), q.z()});
               }
           return cloud;
         });
       }},
      {"float32_patch", 8, 8, "paper depth array",
       [](const DepthPatch& p) {
         return heldBytes([&] { return DepthPatch(p.cameraPtr(), Grid<float>(p.depth())); });
       }},
      {"u16_patch", 8, 8, "paper depth array",
       [](const DepthPatch& p) { return heldBytes([&] { return encodeDepthU16(p.depth()); }); }},
  };

  Report report("memory");
  for (const double target : {1.0, 0.35}) {
    const DepthPatch patch = patchAtRatio(camera, target);
    const double e = patch.acquisitionRatio();
    const double valid = double(patch.validCount());
    char tag[32];
    std::snprintf(tag, sizeof tag, "e%.2f", target);
    for (const Structure& s : structures) {
      const double bytes = double(s.bytes(patch));
      char notes[160];
      std::snprintf(notes, sizeof notes, "measured e = %.4f; %.0f bytes allocated; %s", e, bytes,
                    "camera model and ray table excluded (shared, reported separately)");
      report.add({std::string(s.name) + "_" + tag + "_per_pixel", bytes / pixels, "B/pixel",
                  s.paper_name, target == 1.0 ? s.paper_e1 : s.paper_e35, notes});
      report.add({std::string(s.name) + "_" + tag + "_per_valid_point", bytes / valid, "B/point",
                  "", std::nullopt, notes});
    }
  }
  const double table = double(camera->rayTableBytes());
  report.add({"ray_table_per_pixel", table / pixels, "B/pixel", "", std::nullopt,
              "one float x and y per pixel, held once per camera by CameraModel"});
  report.add({"ray_table_per_pixel_over_50_patches", table / pixels / 50, "B/pixel", "",
              std::nullopt, "its share per patch when a scan holds 50 patches of one camera"});
  report.write(out_path);
  return 0;
}

}  // namespace gridscan::bench

int main(int argc, char** argv) {
  return gridscan::bench::run(argc > 1 ? argv[1] : "build/bench/memory.json");
}

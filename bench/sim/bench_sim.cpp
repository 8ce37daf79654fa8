// Bench suite `sim`: the simulator's two costs. The per-pattern shading step (one 1280x1024 8-bit
// camera image from the cast view, on one core; goal >= 50 frames/s), beside the memory floor of
// writing those 1280x1024 bytes once; and ray-casting a view of a 100k-triangle mesh (goal < 1 s).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "bench/report.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"

namespace gridscan::bench {
namespace {

using Clock = std::chrono::steady_clock;

// Seconds per call of `body`: the best of 5 batches of `calls`, after a warm-up call.
template <typename Body>
double secondsPerCall(int calls, Body body) {
  body(0);
  double best = 1e30;
  for (int batch = 0; batch < 5; ++batch) {
    const auto start = Clock::now();
    for (int i = 0; i < calls; ++i) body(batch * calls + i);
    best = std::min(best, std::chrono::duration<double>(Clock::now() - start).count() / calls);
  }
  return best;
}

// A 200 x 160 mm rolling surface around z = 400, as an (n x n)-vertex grid: 2 (n-1)^2 triangles.
std::shared_ptr<const sim::TriangleMesh> heightField(int n) {
  auto mesh = std::make_shared<sim::TriangleMesh>();
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -100 + 200.0 * i / (n - 1), y = -80 + 160.0 * j / (n - 1);
      const double z = 400 + 12 * std::sin(x / 9) * std::cos(y / 11) + 0.002 * x * x;
      mesh->vertices.emplace_back(float(x), float(y), float(z));
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const auto a = std::uint32_t(j * n + i), b = a + 1, c = a + std::uint32_t(n), d = c + 1;
      mesh->triangles.push_back({a, b, d});
      mesh->triangles.push_back({a, d, c});
    }
  return mesh;
}

int run(const char* out_path) {
  Report report("sim");
  const sim::RigSpec rig;  // 1280x1024, 8 bits, shot and read noise on
  const PatternSequence sequence;
  const int threads = int(std::thread::hardware_concurrency());

  {
    const sim::ViewRenderer renderer(rig, sim::namedScene("part"), 0);
    Image8 frame(rig.camera.intrinsics.width, rig.camera.intrinsics.height);
    const double noisy = secondsPerCall(20, [&](int i) {
      renderer.render(sequence, i % sequence.count(), std::uint64_t(i), frame.view());
    });
    volatile std::uint8_t sink = 0;  // a read after each fill keeps the fill from being elided
    const double floor = secondsPerCall(200, [&](int i) {
      std::memset(frame.data(), i & 0xff, frame.bytes());
      sink = frame[std::size_t(i) % frame.size()];
    });
    sim::RigSpec quiet = rig;
    quiet.camera.shot_noise = false, quiet.camera.read_noise_e = 0;
    sim::ViewRenderer silent(quiet, sim::namedScene("part"), 0);
    const double noiseless = secondsPerCall(
        20, [&](int i) { silent.render(sequence, i % sequence.count(), 0, frame.view()); });
    const std::string scene = "part scene view 0, 1280x1024 8-bit, one core";
    report.add({"shade_8bit_frames_per_s", 1 / noisy, "frames/s", "", std::nullopt,
                scene + ", shot + read noise; goal >= 50"});
    report.add({"shade_8bit_ms_per_frame", 1e3 * noisy, "ms",
                "memory floor: write 1280x1024 bytes once", 1e3 * floor,
                scene + ", shot + read noise"});
    report.add({"shade_8bit_noiseless_ms_per_frame", 1e3 * noiseless, "ms",
                "memory floor: write 1280x1024 bytes once", 1e3 * floor, scene + ", noise off"});
  }

  {
    sim::Scene scene;
    scene.name = "bench height field";
    scene.objects.push_back({"surface", heightField(225), Pose::identity(), 0.7});
    const std::size_t triangles =
        std::get<std::shared_ptr<const sim::TriangleMesh>>(scene.objects[0].shape)
            ->triangles.size();
    scene.views = {Pose::identity()};
    std::size_t valid = 0;
    const double cast = secondsPerCall(1, [&](int) {
      const sim::ViewRenderer renderer(rig, scene, 0);
      valid = renderer.truth().depth.validCount();
    });
    char notes[200];
    std::snprintf(notes, sizeof notes,
                  "%zu triangles (Embree BVH build included), 1280x1024 camera rays + shadow rays, "
                  "%d threads, %zu valid pixels; goal < 1 s",
                  triangles, threads, valid);
    report.add({"raycast_mesh_100k_view_s", cast, "s", "", std::nullopt, notes});
  }
  report.write(out_path);
  return 0;
}

}  // namespace
}  // namespace gridscan::bench

int main(int argc, char** argv) {
  return gridscan::bench::run(argc > 1 ? argv[1] : "build/bench/sim.json");
}

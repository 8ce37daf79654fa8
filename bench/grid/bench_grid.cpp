// Bench suite `grid`: the paper's grid algorithms (section 4) on a 1280x1024 sphere-on-plane patch
// at e ~ 0.65 from the default camera, against PCL, Open3D and OpenCV on the same data in the same
// run, and against the memory floor of each operation (reading its inputs and writing its outputs
// once). Then the paper's Table 3: overlap detection by nearest-point search on each of the
// paper's representations. Last, the three operations on two views of the simulator's `part`.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "bench/grid/peers.h"
#include "bench/report.h"
#include "bench/timing.h"
#include "pipeline/core/representations.h"
#include "pipeline/geometry/nearest_point.h"
#include "pipeline/geometry/normals.h"
#include "pipeline/geometry/triangulate.h"
#include "sim/default_rig.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/sphere_on_plane.h"
#include "sim/view_renderer.h"

namespace gridscan::bench {
namespace {

// What the compiler makes of the hot loops (GCC 12 -O3, checked with -fopt-info-vec and objdump).
// Every hot row function is built twice (target_clones): x86-64 baseline SSE2 and AVX2 without FMA,
// which this CPU runs; both give bit-identical results (checked on all three operations).
constexpr const char* kTriangulateSimd =
    "SIMD: the cell-code loop is auto-vectorised (8 cells per AVX2 instruction, branch-free "
    "connectivity tests) into a row of 32-bit codes in L1, narrowed to one byte per cell into the "
    "CellMesh's uninitialised storage (no zero-fill); each row band writes its own rows, with no "
    "counting pass";
constexpr const char* kNormalsSimd =
    "SIMD: the row loop is auto-vectorised, 8 pixels per iteration in the AVX2 clone (135 "
    "instructions); selects are bit masks and 1/sqrt is 3 Newton steps, because GCC's default "
    "-ftrapping-math and -fmath-errno keep a float select or std::sqrt as a branch";
constexpr const char* kNearestSimd =
    "SIMD: projection of a source row and the window-inside test auto-vectorised; the 5x5 window "
    "is searched one window row per 8-lane vector (GCC vector extensions), the minimum by a MINPS "
    "down the rows (which skips invalid pixels' NaN by itself) and 3 lane swaps, its first "
    "position by the same on integers; rows in chunks of 8 that the threads take in turn";

constexpr int kReps = 21;     // our operations and the floors: a few ms each
constexpr int kPeerReps = 5;  // the peers: 20 ms to seconds each
constexpr double kPi = 3.14159265358979323846;

std::string format(const char* fmt, auto... args) {
  char buffer[2048];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}

// ---- The memory floor ----

using Bytes = std::span<const std::byte>;
template <typename T>
Bytes bytesOf(const T* data, std::size_t count) {
  return {reinterpret_cast<const std::byte*>(data), count * sizeof(T)};
}

// Reads every input byte once (a sum the compiler cannot drop) and writes `out_bytes` bytes of
// `out` once, split over `threads` threads: what no implementation of the operation can beat.
double floorMs(const std::vector<Bytes>& inputs, std::vector<std::byte>& out, std::size_t out_bytes,
               int threads) {
  static std::atomic<std::uint64_t> sink;
  auto part = [&](int t) {
    std::uint64_t sum = 0;
    for (const Bytes in : inputs) {
      const std::size_t words = in.size() / 8;
      const std::size_t begin = words * std::size_t(t) / std::size_t(threads);
      const std::size_t end = words * std::size_t(t + 1) / std::size_t(threads);
      const auto* p = reinterpret_cast<const std::uint64_t*>(in.data());
      for (std::size_t i = begin; i < end; ++i) sum += p[i];
    }
    const std::size_t begin = out_bytes * std::size_t(t) / std::size_t(threads);
    const std::size_t end = out_bytes * std::size_t(t + 1) / std::size_t(threads);
    std::memset(out.data() + begin, int(sum & 0x7f), end - begin);
    sink += sum;
  };
  out.resize(std::max(out.size(), out_bytes));
  return medianMs(kReps, [&] {
    std::vector<std::jthread> workers;
    for (int t = 1; t < threads; ++t) workers.emplace_back(part, t);
    part(0);
  });
}

// ---- Data for the peers ----

OrganizedCloud organized(const DepthPatch& patch) {
  OrganizedCloud cloud{patch.width(), patch.height(), std::vector<float>(3 * patch.depth().size())};
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      const Eigen::Vector3f p = patch.point(u, v);
      std::copy(p.data(), p.data() + 3,
                cloud.xyz.begin() + 3 * (std::ptrdiff_t(v) * patch.width() + u));
    }
  return cloud;
}

// The valid points of `patch` moved by `to_frame` (3 floats each), and their pixel indices.
std::vector<float> validPoints(const DepthPatch& patch, const Pose& to_frame,
                               std::vector<std::int32_t>& pixels) {
  std::vector<float> xyz;
  pixels.clear();
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u)
      if (patch.valid(u, v)) {
        const Eigen::Vector3d p = to_frame * patch.point(u, v).cast<double>();
        xyz.insert(xyz.end(), {float(p.x()), float(p.y()), float(p.z())});
        pixels.push_back(v * patch.width() + u);
      }
  return xyz;
}

// ---- Triangle sets ----

Triangles canonical(std::span<const Triangles::value_type> in) {
  Triangles out;
  out.reserve(in.size());
  for (auto t : in) {  // rotate the smallest index first, keeping the winding
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct SetComparison {
  std::size_t equal = 0, ours_only = 0, peer_only = 0, near_threshold = 0;
};

// Counts the triangles in both sets and in one only; and of those in one only, how many have an
// edge whose slope (connectivity.h) is within 25% of max_slope, where our depth-step test and
// PCL's 3D angle test can fall on different sides.
SetComparison compareTriangles(std::span<const Triangles::value_type> ours, const Triangles& peer,
                               const DepthPatch& patch, float max_slope) {
  const Triangles a = canonical(ours), b = canonical(peer);
  Triangles only_a, only_b;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(only_a));
  std::set_difference(b.begin(), b.end(), a.begin(), a.end(), std::back_inserter(only_b));
  SetComparison c{a.size() - only_a.size(), only_a.size(), only_b.size(), 0};
  const CameraIntrinsics& in = patch.camera().intrinsics();
  const int w = patch.width();
  auto slope = [&](std::uint32_t i, std::uint32_t j) {
    const int du = std::abs(int(i % unsigned(w)) - int(j % unsigned(w)));
    const int dv = std::abs(int(i / unsigned(w)) - int(j / unsigned(w)));
    const double s = std::sqrt(du * du / (in.fx * in.fx) + dv * dv / (in.fy * in.fy));
    const double di = patch.depth()[i], dj = patch.depth()[j];
    return std::abs(di - dj) / (s * std::max(di, dj));
  };
  for (const Triangles* only : {&only_a, &only_b})
    for (const auto& t : *only) {
      bool near = false;
      for (int k = 0; k < 3; ++k) {
        const double r = slope(t[std::size_t(k)], t[std::size_t((k + 1) % 3)]) / max_slope;
        near |= r > 0.75 && r < 1.25;
      }
      c.near_threshold += near;
    }
  return c;
}

// ---- Normal accuracy ----

// Pixels whose 21x21 neighbourhood (the widest peer window) lies on one surface of the scene and
// which see it at less than 75 degrees of incidence: where every method should be right. The
// neighbourhood is checked at its centre, corners and edge midpoints; the scene's boundaries (a
// circle of 300 pixels and straight lines) cannot slip between those.
std::vector<std::size_t> accuracyPixels(const DepthPatch& patch, const sim::SphereOnPlane& scene) {
  const int w = patch.width(), h = patch.height(), r = 10;
  auto label = [&](int u, int v) {
    const float d = patch.depth()(u, v);
    return std::isnan(d) ? 0 : d == float(scene.plane_z) ? 1 : 2;
  };
  std::vector<std::size_t> out;
  for (int v = r; v < h - r; ++v)
    for (int u = r; u < w - r; ++u) {
      const int l = label(u, v);
      if (l == 0 || label(u - r, v) != l || label(u + r, v) != l || label(u, v - r) != l ||
          label(u, v + r) != l || label(u - r, v - r) != l || label(u + r, v + r) != l ||
          label(u - r, v + r) != l || label(u + r, v - r) != l)
        continue;
      const Eigen::Vector3d p = patch.point(u, v).cast<double>();
      if (scene.normalAt(p).dot(-p.normalized()) > std::cos(75 * kPi / 180))
        out.push_back(std::size_t(v) * std::size_t(w) + std::size_t(u));
    }
  return out;
}

struct Accuracy {
  double median = 0, p99 = 0;  // degrees, sign ignored (Open3D's normals are unoriented)
  double missing = 0;          // fraction of the pixels with no normal
};

Accuracy accuracy(const DepthPatch& patch, const sim::SphereOnPlane& scene,
                  const std::vector<std::size_t>& pixels, auto normal_of) {
  std::vector<double> errors;
  std::size_t missing = 0;
  for (const std::size_t i : pixels) {
    const Eigen::Vector3d n = normal_of(i);
    if (!n.allFinite() || n.norm() == 0) {
      ++missing;
      continue;
    }
    const int u = int(i % std::size_t(patch.width())), v = int(i / std::size_t(patch.width()));
    const Eigen::Vector3d truth = scene.normalAt(patch.point(u, v).cast<double>());
    errors.push_back(std::atan2(n.cross(truth).norm(), std::abs(n.dot(truth))) * 180 / kPi);
  }
  std::sort(errors.begin(), errors.end());
  if (errors.empty()) return {0, 0, 1};
  return {errors[errors.size() / 2], errors[errors.size() * 99 / 100],
          double(missing) / double(pixels.size())};
}

std::string describe(const Accuracy& a) {
  return format("normal error vs analytic on %s: median %.4f deg, p99 %.4f deg, %.2f%% missing",
                "interior pixels (21x21 on one surface, incidence < 75 deg)", a.median, a.p99,
                100 * a.missing);
}

}  // namespace

int run(const char* out_path) {
  Report report("grid");
  const auto camera = CameraModel::shared(sim::defaultCameraIntrinsics());
  const sim::SphereOnPlane scene;
  const DepthPatch patch = sim::renderDepth(scene, camera);
  const Pose second_pose = sim::orbitPose(scene.sphere_centre, {0.05, 0.16, 0.0});
  const DepthPatch second = sim::renderDepth(scene, camera, second_pose);
  const std::size_t pixels = patch.depth().size();
  const double ray_bytes = double(camera->rayTableBytes());
  const std::string input = format("input: 1280x1024 sphere-on-plane, e = %.3f, default camera",
                                   patch.acquisitionRatio());
  std::printf("%s; second view e = %.3f, %zu valid points\n", input.c_str(),
              second.acquisitionRatio(), second.validCount());
  std::vector<std::byte> scratch;
  const double speedup = twoThreadSpeedup();
  report.add({"machine_two_thread_speedup", speedup, "x", "", std::nullopt,
              "two threads spinning vs one, measured at the start of this run: the most any "
              "2-thread row below can gain over 1 thread here"});

  // ---- Triangulation: one code per cell, expanded to the index list where a consumer needs it
  // ----
  const ConnectivityOptions connectivity;
  CellMesh cells;
  const double tri_ms = medianMs(kReps, [&] { triangulate(patch, cells, connectivity); });
  const double tri_fresh_ms =
      medianMs(kReps, [&] { CellMesh m = triangulate(patch, connectivity); });
  const std::size_t code_bytes = cells.codes.size();
  const double tri_floor = floorMs({bytesOf(patch.depth().data(), pixels)}, scratch, code_bytes, 1);
  const double tri2_ms = medianMs(kReps, [&] { triangulate(patch, cells, connectivity, 2); });
  const double tri_floor2 =
      floorMs({bytesOf(patch.depth().data(), pixels)}, scratch, code_bytes, 2);
  GridMesh mesh;
  const double expand_ms = medianMs(kReps, [&] { expand(cells, mesh); });
  const std::size_t tri_bytes = mesh.triangles.size() * sizeof(mesh.triangles[0]);
  const double expand_floor =
      floorMs({bytesOf(cells.codes.data(), code_bytes)}, scratch, tri_bytes, 1);
  const double expand2_ms = medianMs(kReps, [&] { expand(cells, mesh, 2); });
  const OrganizedCloud cloud = organized(patch);
  const float angle_tolerance = float(std::atan(1.0 / connectivity.max_slope));
  Triangles pcl_triangles;
  const double pcl_mesh_ms = pclOrganizedFastMesh(cloud, angle_tolerance, kPeerReps, pcl_triangles);
  const SetComparison sets =
      compareTriangles(mesh.triangles, pcl_triangles, patch, connectivity.max_slope);
  std::printf(
      "triangulation into codes: ours %.2f / %.2f ms (1 / 2 threads), floor %.2f / %.2f ms, PCL "
      "%.1f ms; expansion to %zu triangles %.2f / %.2f ms, floor %.2f ms\n",
      tri_ms, tri2_ms, tri_floor, tri_floor2, pcl_mesh_ms, mesh.triangles.size(), expand_ms,
      expand2_ms, expand_floor);
  const std::string tri_notes = format(
      "%s; 1 thread; into cell codes (one byte per cell: which triangles, which diagonal), output "
      "reused (no allocation after the first patch); %zu triangles. PCL with the equivalent cut: "
      "angle tolerance atan(1/max_slope) = %.2f deg, no distance tolerance, no max edge length, "
      "viewpoint at the camera; PCL's diagonal rule is ours (smaller |dz|, a-d on a tie) and so "
      "is its winding; PCL writes its index list, which the codes replace. %s",
      input.c_str(), mesh.triangles.size(), angle_tolerance * 180 / kPi, kTriangulateSimd);
  report.add({"triangulate", tri_ms, "ms", "PCL OrganizedFastMesh TRIANGLE_ADAPTIVE_CUT",
              pcl_mesh_ms, tri_notes});
  report.add({"triangulate_vs_floor", tri_ms, "ms", "memory floor", tri_floor,
              format("read the depth (%.1f MB) and write one byte a cell (%.1f MB) once, 1 thread",
                     patch.depth().bytes() / 1e6, code_bytes / 1e6)});
  report.add({"triangulate_2_threads", tri2_ms, "ms", "PCL OrganizedFastMesh TRIANGLE_ADAPTIVE_CUT",
              pcl_mesh_ms,
              "ours on 2 threads (two row bands, each writing its rows' codes in place); PCL on 1 "
              "(it has no parallel mesher); the codes are the same"});
  report.add({"triangulate_2_threads_vs_floor", tri2_ms, "ms", "memory floor, 2 threads",
              tri_floor2, "the same floor on 2 threads"});
  report.add({"triangulate_fresh_output", tri_fresh_ms, "ms",
              "PCL OrganizedFastMesh TRIANGLE_ADAPTIVE_CUT", pcl_mesh_ms,
              "a new CellMesh per call, its allocation inside the clock"});
  report.add({"triangulate_bytes", double(code_bytes), "bytes", "index list (GridMesh)",
              double(tri_bytes),
              format("the codes, one byte per cell, against the same %zu triangles as three 32-bit "
                     "pixel indices each (%.2f bytes per pixel against %.2f)",
                     mesh.triangles.size(), double(code_bytes) / double(pixels),
                     double(tri_bytes) / double(pixels))});
  report.add({"expand_index_list_vs_floor", expand_ms, "ms", "memory floor", expand_floor,
              format("the codes expanded to the index list (GridMesh, reused), for a consumer that "
                     "needs one; 1 thread; floor: read the codes and write the triangles (%.1f "
                     "MB) once",
                     tri_bytes / 1e6)});
  report.add({"expand_index_list_2_threads", expand2_ms, "ms", "", std::nullopt,
              "the same on 2 threads (the rows' triangle counts from the codes first)"});
  report.add(
      {"triangulate_triangles", double(mesh.triangles.size()), "triangles",
       "PCL OrganizedFastMesh TRIANGLE_ADAPTIVE_CUT", double(pcl_triangles.size()),
       format("the sets compared as oriented triangles: %zu equal, %zu ours only, %zu PCL "
              "only; of the %zu that differ, %zu have an edge within 25%% of the cut (slope "
              "%.1f), where the two tests can disagree: PCL measures the 3D angle between the "
              "edge and the viewing ray, we the depth step over the nominal footprint (which "
              "ignores the distortion, and the ray's tilt off the axis)",
              sets.equal, sets.ours_only, sets.peer_only, sets.ours_only + sets.peer_only,
              sets.near_threshold, double(connectivity.max_slope))});

  // ---- Normals ----
  NormalMap normals;
  const double nrm_ms = medianMs(kReps, [&] { pointNormals(patch, normals, connectivity); });
  const double nrm2_ms = medianMs(kReps, [&] { pointNormals(patch, normals, connectivity, 2); });
  const std::vector<Bytes> nrm_inputs = {bytesOf(patch.depth().data(), pixels),
                                         bytesOf(camera->rayX().data(), pixels),
                                         bytesOf(camera->rayY().data(), pixels)};
  const double nrm_floor = floorMs(nrm_inputs, scratch, normals.bytes(), 1);
  const double nrm_floor2 = floorMs(nrm_inputs, scratch, normals.bytes(), 2);
  const std::vector<std::size_t> interior = accuracyPixels(patch, scene);
  const Accuracy ours_acc = accuracy(patch, scene, interior, [&](std::size_t i) {
    return Eigen::Vector3d(normals.x[i], normals.y[i], normals.z[i]);
  });
  auto packed = [](const std::vector<float>& n) {
    return [&n](std::size_t i) { return Eigen::Vector3d(n[3 * i], n[3 * i + 1], n[3 * i + 2]); };
  };
  std::vector<float> pcl_avg, pcl_cov, fals, o3d_sparse;
  const double pcl_avg_ms = pclIntegralImageNormals(cloud, false, kPeerReps, pcl_avg);
  const double pcl_cov_ms = pclIntegralImageNormals(cloud, true, kPeerReps, pcl_cov);
  int fals_threads = 0, o3d_threads = 0;
  const double fals_ms =
      opencvFalsNormals(cloud, camera->intrinsics(), kPeerReps, fals, fals_threads);
  std::vector<std::int32_t> patch_pixels;
  const std::vector<float> patch_points = validPoints(patch, Pose::identity(), patch_pixels);
  const double o3d_nrm_ms = open3dEstimateNormals(patch_points, 3, o3d_sparse, o3d_threads);
  std::vector<float> o3d(3 * pixels, std::nanf(""));
  for (std::size_t k = 0; k < patch_pixels.size(); ++k)
    std::copy_n(o3d_sparse.begin() + std::ptrdiff_t(3 * k), 3,
                o3d.begin() + std::ptrdiff_t(3 * std::size_t(patch_pixels[k])));
  std::printf(
      "normals: ours %.2f / %.2f ms (1 / 2 threads), floor %.2f ms, FALS %.1f, PCL %.1f / "
      "%.1f, Open3D %.0f ms\n",
      nrm_ms, nrm2_ms, nrm_floor, fals_ms, pcl_avg_ms, pcl_cov_ms, o3d_nrm_ms);
  const std::string nrm_notes =
      format("%s; ours: 4-neighbour central differences of ray * depth, %s. %s", input.c_str(),
             describe(ours_acc).c_str(), kNormalsSimd);
  report.add(
      {"point_normals_2_threads", nrm2_ms, "ms",
       format("OpenCV rgbd RgbdNormals FALS (window 5, %d threads)", fals_threads), fals_ms,
       nrm_notes + format("; ours on 2 threads (row bands), as OpenCV's parallel_for; FALS "
                          "(pinhole K, no distortion): %s",
                          describe(accuracy(patch, scene, interior, packed(fals))).c_str())});
  report.add({"point_normals_2_threads_vs_open3d", nrm2_ms, "ms",
              format("Open3D EstimateNormals (knn 30, %d OpenMP threads)", o3d_threads), o3d_nrm_ms,
              format("on the %zu valid points; unoriented; %s", patch_points.size() / 3,
                     describe(accuracy(patch, scene, interior, packed(o3d))).c_str())});
  report.add({"point_normals", nrm_ms, "ms",
              "PCL IntegralImageNormalEstimation AVERAGE_3D_GRADIENT", pcl_avg_ms,
              format("ours and PCL on 1 thread; PCL defaults (smoothing 10, max depth change "
                     "0.02): %s",
                     describe(accuracy(patch, scene, interior, packed(pcl_avg))).c_str())});
  report.add({"point_normals_vs_pcl_covariance_matrix", nrm_ms, "ms",
              "PCL IntegralImageNormalEstimation COVARIANCE_MATRIX", pcl_cov_ms,
              format("both on 1 thread, PCL defaults: %s",
                     describe(accuracy(patch, scene, interior, packed(pcl_cov))).c_str())});
  report.add({"point_normals_vs_floor", nrm_ms, "ms", "memory floor, 1 thread", nrm_floor,
              format("read depth and both ray tables (%.1f MB) and write the three normal planes "
                     "(%.1f MB) once",
                     (patch.depth().bytes() + ray_bytes) / 1e6, normals.bytes() / 1e6)});
  report.add({"point_normals_2_threads_vs_floor", nrm2_ms, "ms", "memory floor, 2 threads",
              nrm_floor2, "the same floor on 2 threads"});
  std::vector<Eigen::Vector3f> tri_normals;
  const double trin_ms = medianMs(kReps, [&] { tri_normals = triangleNormals(patch, cells); });
  const std::size_t trin_out = tri_normals.size() * sizeof(tri_normals[0]);
  const double trin_floor =
      floorMs({bytesOf(cells.codes.data(), code_bytes), bytesOf(patch.depth().data(), pixels),
               bytesOf(camera->rayX().data(), pixels), bytesOf(camera->rayY().data(), pixels)},
              scratch, trin_out, 1);
  report.add(
      {"triangle_normals_vs_floor", trin_ms, "ms", "memory floor", trin_floor,
       format("%zu triangles visited from the cell codes, 1 thread; floor: read the codes, depth "
              "and rays, write the normals (%.1f MB) once",
              tri_normals.size(), trin_out / 1e6)});

  // ---- Nearest point: every valid point of the second view against the first ----
  const Pose second_to_first = patch.pose().inverse() * second.pose();
  std::vector<std::int32_t> query_pixels;
  const std::vector<float> queries = validPoints(second, second_to_first, query_pixels);
  const std::size_t n_queries = query_pixels.size();
  NearestPoints near;
  NearestPointOptions one_thread, two_threads;
  two_threads.threads = 2;
  const double np1_ms = medianMs(kReps, [&] { nearestPoints(second, patch, near, one_thread); });
  const double np2_ms = medianMs(kReps, [&] { nearestPoints(second, patch, near, two_threads); });
  NearestPoints near_n;
  const double np2n_ms =
      medianMs(kReps, [&] { nearestPoints(second, patch, near_n, two_threads, &normals); });
  const std::vector<Bytes> np_inputs = {
      bytesOf(second.depth().data(), pixels), bytesOf(camera->rayX().data(), pixels),
      bytesOf(camera->rayY().data(), pixels), bytesOf(patch.depth().data(), pixels),
      bytesOf(camera->rayX().data(), pixels), bytesOf(camera->rayY().data(), pixels)};
  const std::size_t np_out = near.index.bytes() + near.distance.bytes();
  const double np_floor1 = floorMs(np_inputs, scratch, np_out, 1);
  const double np_floor2 = floorMs(np_inputs, scratch, np_out, 2);
  std::vector<Bytes> npn_inputs = np_inputs;
  npn_inputs.push_back(bytesOf(normals.x.data(), 3 * pixels));
  const double npn_floor2 = floorMs(npn_inputs, scratch, np_out + near_n.normal.bytes(), 2);

  std::vector<std::int32_t> kd_index;
  std::vector<float> kd_distance;
  const double kd_ms = open3dKdTreeNearest(patch_points, queries, 2, 3, kd_index, kd_distance);
  // Our recall against the exact answer (the kd-tree's) in the overlap: queries whose exact
  // nearest point is within 0.3 mm.
  std::size_t overlap = 0, recalled = 0;
  for (std::size_t k = 0; k < n_queries; ++k) {
    if (kd_distance[k] > 0.3f) continue;
    ++overlap;
    const std::size_t p = std::size_t(query_pixels[k]);
    recalled += near.index[p] == patch_pixels[std::size_t(kd_index[k])] ||
                std::abs(near.distance[p] - kd_distance[k]) < 2e-4f;
  }
  // PCL OrganizedNeighbor takes milliseconds per query here (see the notes), so it runs on every
  // k-th query, and its time is scaled to all of them.
  const std::size_t stride = std::max<std::size_t>(1, n_queries / 1000);
  std::vector<float> sampled;
  std::vector<std::int32_t> sampled_exact, on_pixel;
  for (std::size_t k = 0; k < n_queries; k += stride) {
    sampled.insert(sampled.end(), &queries[3 * k], &queries[3 * k + 3]);
    sampled_exact.push_back(patch_pixels[std::size_t(kd_index[k])]);
  }
  const double on_sample_ms = pclOrganizedNeighbor(cloud, sampled, 2, 1, on_pixel);
  const double on_ms = on_sample_ms * double(n_queries) / double(sampled_exact.size());
  std::size_t on_same = 0;
  for (std::size_t k = 0; k < sampled_exact.size(); ++k) on_same += on_pixel[k] == sampled_exact[k];
  std::vector<std::int32_t> radius_pixel;
  const double radius_ms = pclOrganizedRadius(cloud, queries, 0.3f, 2, 3, radius_pixel);
  std::size_t radius_same = 0, radius_overlap = 0;
  for (std::size_t k = 0; k < n_queries; ++k) {
    if (kd_distance[k] > 0.3f) continue;
    ++radius_overlap;
    radius_same += radius_pixel[k] == patch_pixels[std::size_t(kd_index[k])];
  }
  std::printf(
      "nearest point: ours %.2f ms (2 threads), Open3D %.1f ms, PCL %.0f ms (scaled), PCL "
      "radius %.1f ms\n",
      np2_ms, kd_ms, on_ms, radius_ms);
  const std::string np_notes = format(
      "%zu queries (every valid point of a second view, 9.6 deg around the sphere) against the "
      "first patch; 5x5 window; recall against the kd-tree's exact answer in the overlap (exact "
      "match within 0.3 mm, %zu queries): %.5f. %s",
      n_queries, overlap, double(recalled) / double(overlap), kNearestSimd);
  report.add({"nearest_point_2_threads", np2_ms, "ms",
              "Open3D KDTreeFlann, build + 1-NN queries, 2 threads", kd_ms,
              np_notes + "; ours on 2 threads; Open3D builds its tree on 1 thread (it has "
                         "no parallel build) and queries on 2 (std::thread, as ours)"});
  report.add(
      {"nearest_point_2_threads_vs_pcl", np2_ms, "ms",
       "PCL OrganizedNeighbor, 1-NN, 2 threads (scaled from a sample)", on_ms,
       format("timed on every %zu-th query (%zu queries, 2 threads, %.0f ms, projection-matrix "
              "fit included) and scaled to all %zu: %.2f ms per query. Its search starts at "
              "the projected pixel and only shrinks its bound when a ring of pixels improves "
              "the answer; when the projected pixel is already the nearest (the usual case "
              "for overlapping views) the bound stays the whole image and it tests every "
              "pixel. Its eps is loosened so it accepts a distorted lens (its pinhole fit); "
              "its answers equal the exact ones for %.4f of the sample",
              stride, sampled_exact.size(), on_sample_ms, n_queries,
              on_sample_ms / double(sampled_exact.size()),
              double(on_same) / double(sampled_exact.size()))});
  report.add(
      {"nearest_point_2_threads_vs_pcl_radius", np2_ms, "ms",
       "PCL OrganizedNeighbor radiusSearch 0.3 mm + nearest, 2 threads", radius_ms,
       format("not the 1-NN query the suite asks for, but the fair fast use of PCL's organized "
              "search for overlap: the same search object (fit inside the clock) answering "
              "'nearest within 0.3 mm' by radiusSearch, which scans only the box the sphere "
              "projects to; all %zu queries on 2 threads; with its pinhole fit it finds the exact "
              "answer for %.4f of the %zu overlap queries (ours: the recall above)",
              n_queries, double(radius_same) / double(radius_overlap), radius_overlap)});
  report.add({"nearest_point_1_thread", np1_ms, "ms",
              "Open3D KDTreeFlann, build + 1-NN queries, 2 threads", kd_ms,
              "ours on 1 thread against the peer on 2"});
  report.add({"nearest_point_1_thread_vs_floor", np1_ms, "ms", "memory floor, 1 thread", np_floor1,
              format("read both patches' depth and rays (%.1f MB), write index and distance "
                     "(%.1f MB) once",
                     2 * (patch.depth().bytes() + ray_bytes) / 1e6, np_out / 1e6)});
  report.add({"nearest_point_2_threads_vs_floor", np2_ms, "ms", "memory floor, 2 threads",
              np_floor2, "the same floor on 2 threads"});
  report.add({"nearest_point_with_normals_2_threads_vs_floor", np2n_ms, "ms",
              "memory floor, 2 threads", npn_floor2,
              format("also gathers the match's normal into three planes; floor adds reading the "
                     "target normals and writing %.1f MB more",
                     near_n.normal.bytes() / 1e6)});

  // ---- The paper's Table 3: overlap detection on each representation ----
  // The same template (the GridSurface reference path) on each, 1 thread; a source point overlaps
  // when its nearest target point is within 0.3 mm.
  // The five runs take turns, round after round, so that a slow spell of a shared machine falls on
  // all of them alike; each gets the median of its rounds.
  NearestPointOptions overlap_options;
  overlap_options.max_distance = 0.3f;
  const PointArray pa_s(second), pa_t(patch);
  const PointerArray ptr_s(second), ptr_t(patch);
  const DepthArray da_s(second), da_t(patch);
  auto count = [](const NearestPoints& r) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.index.size(); ++i) n += r.index[i] >= 0;
    return n;
  };
  std::size_t found[5] = {};
  const std::function<void()> runs[5] = {
      [&] { found[0] = count(nearestPoints(pa_s, second_to_first, pa_t, overlap_options)); },
      [&] { found[1] = count(nearestPoints(ptr_s, second_to_first, ptr_t, overlap_options)); },
      [&] { found[2] = count(nearestPoints(da_s, second_to_first, da_t, overlap_options)); },
      [&] { found[3] = count(nearestPoints(second, second_to_first, patch, overlap_options)); },
      [&] {
        nearestPoints(second, patch, near, overlap_options);
        found[4] = count(near);
      }};
  std::vector<double> rounds[5];
  for (int round = 0; round < 10; ++round)
    for (int k = 0; k < 5; ++k) {
      const auto start = std::chrono::steady_clock::now();
      runs[k]();
      rounds[k].push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
    }
  double t3_ms[5];
  for (int k = 0; k < 5; ++k) {
    std::sort(rounds[k].begin() + 1, rounds[k].end());  // the first round is the warm-up
    t3_ms[k] = rounds[k][1 + (rounds[k].size() - 1) / 2];
  }
  const double t_pa = t3_ms[0], t_ptr = t3_ms[1], t_da = t3_ms[2], t_fp = t3_ms[3],
               t_fast = t3_ms[4];
  const std::size_t c_pa = found[0], c_ptr = found[1], c_da = found[2], c_fp = found[3],
                    c_fast = found[4];
  const double e = patch.acquisitionRatio();
  const std::string memory = format(
      "memory per pixel at this e = %.2f (paper Table 2 at e = 1 / 0.35; bench_memory counts the "
      "allocations): point array 24 B, pointer array 4 + 24e = %.1f B, depth array 8 B, float32 "
      "patch 4 B, plus the camera's shared ray table (8 B per pixel, once per camera)",
      e, 4 + 24 * e);
  const std::string t3 = format(
      "overlap detection, %zu queries, 1 thread, same template code on "
      "each; overlapping points found: %zu / %zu / %zu / %zu / fast %zu; ",
      n_queries, c_pa, c_ptr, c_da, c_fp, c_fast);
  report.add({"table3_point_array", t_pa / t_pa, "x point array", "paper Table 3 point array", 1.00,
              t3 + format("%.1f ms; ", t_pa) + memory});
  report.add({"table3_pointer_array", t_ptr / t_pa, "x point array", "paper Table 3 pointer array",
              1.38, t3 + format("%.1f ms", t_ptr)});
  report.add({"table3_depth_array_double", t_da / t_pa, "x point array",
              "paper Table 3 depth array", 1.34, t3 + format("%.1f ms", t_da)});
  report.add({"table3_float32_patch", t_fp / t_pa, "x point array", "", std::nullopt,
              t3 + format("%.1f ms; not in the paper (its depth array is double)", t_fp)});
  report.add({"table3_float32_patch_fast_path", t_fast / t_pa, "x point array", "", std::nullopt,
              t3 + format("%.1f ms; the DepthPatch fast path (float, vectorised projection) on the "
                          "same 1 thread",
                          t_fast)});
  report.add({"table3_point_array_ms", t_pa, "ms", "", std::nullopt, "the time behind the ratios"});

  // ---- The `part` scene: views 0 and 1 of its turntable (45 degrees apart), true depth ----
  const sim::Scene part = sim::namedScene("part");
  const sim::RigSpec rig;
  const DepthPatch part0 = sim::ViewRenderer(rig, part, 0).truth().depth;
  const DepthPatch part1 = sim::ViewRenderer(rig, part, 1).truth().depth;
  const std::string part_input =
      format("input: the part scene, view 0 (e = %.3f), true depth from the simulator",
             part0.acquisitionRatio());
  CellMesh part_cells;
  const double part_tri_ms = medianMs(kReps, [&] { triangulate(part0, part_cells, connectivity); });
  const GridMesh part_mesh = expand(part_cells);
  Triangles part_pcl;
  const double part_pcl_ms =
      pclOrganizedFastMesh(organized(part0), angle_tolerance, kPeerReps, part_pcl);
  const SetComparison part_sets =
      compareTriangles(part_mesh.triangles, part_pcl, part0, connectivity.max_slope);
  report.add({"part_triangulate", part_tri_ms, "ms", "PCL OrganizedFastMesh TRIANGLE_ADAPTIVE_CUT",
              part_pcl_ms,
              format("%s; 1 thread, into cell codes; %zu triangles: %zu equal to PCL's, %zu ours "
                     "only, %zu PCL only, %zu of those with an edge within 25%% of the cut",
                     part_input.c_str(), part_mesh.triangles.size(), part_sets.equal,
                     part_sets.ours_only, part_sets.peer_only, part_sets.near_threshold)});
  const double part_tri2_ms =
      medianMs(kReps, [&] { triangulate(part0, part_cells, connectivity, 2); });
  report.add({"part_triangulate_2_threads", part_tri2_ms, "ms",
              "PCL OrganizedFastMesh TRIANGLE_ADAPTIVE_CUT", part_pcl_ms,
              part_input + "; ours on 2 threads, PCL on 1"});
  report.add(
      {"part_triangulate_vs_floor", part_tri_ms, "ms", "memory floor",
       floorMs({bytesOf(part0.depth().data(), part0.depth().size())}, scratch,
               part_cells.codes.size(), 1),
       format("read the depth and write one byte a cell (%.1f MB) once, 1 thread; the index list "
              "would be %.1f MB (%.2f triangles per pixel; the sphere-on-plane's %.2f)",
              part_cells.codes.size() / 1e6,
              part_mesh.triangles.size() * sizeof(part_mesh.triangles[0]) / 1e6,
              double(part_mesh.triangles.size()) / double(pixels),
              double(mesh.triangles.size()) / double(pixels))});
  NormalMap part_normals;
  const double part_nrm_ms =
      medianMs(kReps, [&] { pointNormals(part0, part_normals, connectivity, 2); });
  std::vector<float> part_fals;
  int part_fals_threads = 0;
  const double part_fals_ms = opencvFalsNormals(organized(part0), camera->intrinsics(), kPeerReps,
                                                part_fals, part_fals_threads);
  report.add({"part_point_normals_2_threads", part_nrm_ms, "ms",
              format("OpenCV rgbd RgbdNormals FALS (window 5, %d threads)", part_fals_threads),
              part_fals_ms, part_input + "; ours on 2 threads"});
  NearestPoints part_near;
  const double part_np_ms =
      medianMs(kReps, [&] { nearestPoints(part1, part0, part_near, two_threads); });
  std::vector<std::int32_t> part_pixels, part_query_pixels, part_kd;
  const std::vector<float> part_points = validPoints(part0, Pose::identity(), part_pixels);
  const std::vector<float> part_queries =
      validPoints(part1, part0.pose().inverse() * part1.pose(), part_query_pixels);
  std::vector<float> part_kd_distance;
  const double part_kd_ms =
      open3dKdTreeNearest(part_points, part_queries, 2, 3, part_kd, part_kd_distance);
  std::size_t part_overlap = 0, part_recalled = 0;
  for (std::size_t k = 0; k < part_query_pixels.size(); ++k) {
    if (part_kd_distance[k] > 0.3f) continue;
    ++part_overlap;
    const std::size_t q = std::size_t(part_query_pixels[k]);
    part_recalled += part_near.index[q] == part_pixels[std::size_t(part_kd[k])] ||
                     std::abs(part_near.distance[q] - part_kd_distance[k]) < 2e-4f;
  }
  report.add({"part_nearest_point_2_threads", part_np_ms, "ms",
              "Open3D KDTreeFlann, build + 1-NN queries, 2 threads", part_kd_ms,
              format("%zu queries (every valid point of view 1) against view 0; 5x5 window; "
                     "recall against the kd-tree in the overlap (exact match within 0.3 mm, %zu "
                     "queries): %.5f",
                     part_query_pixels.size(), part_overlap,
                     double(part_recalled) / double(part_overlap))});

  report.write(out_path);
  return 0;
}

}  // namespace gridscan::bench

int main(int argc, char** argv) {
  return gridscan::bench::run(argc > 1 ? argv[1] : "build/bench/grid.json");
}

#include "bench/merge/merge_methods.h"

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "bench/merge/merge_views.h"
#include "bench/merge/mesh_accuracy.h"
#include "bench/merge/peers.h"
#include "bench/merge/process_memory.h"
#include "bench/report.h"
#include "bench/timing.h"
#include "pipeline/geometry/normals.h"
#include "pipeline/io/merged_ply.h"
#include "pipeline/io/ply_read.h"
#include "pipeline/merge/merged_mesh.h"
#include "pipeline/merge/overlap_removal.h"
#include "sim/scene/named_scenes.h"

namespace gridscan::bench {
namespace {

// A voxel of 0.1 mm is a little finer than the rig's footprint (0.12 mm a pixel at 400 mm), the
// finest at which most voxels near the surface still see a sample; 0.2 mm is what a user would
// try first. The truncation is 4 voxels, many times the noise (0.025 mm), so that the zero
// crossing is interpolated from several voxels.
constexpr double kTruncationVoxels = 4;
// Open3D's tutorial trims the vertices below the 1% quantile of the densities.
constexpr double kTrimQuantile = 0.01;

MeshRun runOurs(const std::filesystem::path& dir) {
  std::vector<DepthPatch> patches = readMergeViews(dir, false);
  MeshRun run;
  run.input_rss_kb = currentRssKb();
  const std::filesystem::path ply = dir / "ours.ply";
  const auto start = std::chrono::steady_clock::now();
  OverlapOptions overlap;
  overlap.threads = 0;
  const OverlapReport removed = removeOverlaps(patches, overlap);
  MergeOptions merge;
  merge.threads = 0;
  const MergedMesh mesh = mergePatches(patches, merge);
  writeMergedPly(ply, patches, mesh);
  run.ms = elapsedMs(start);
  run.peak_rss_kb = peakRssKb();
  std::size_t masked = 0;
  for (const OverlapPatchCounts& c : removed.patches) masked += c.masked;
  run.notes = format("%zu points masked, %zu grid triangles dropped, a %.1f MB PLY, %d threads",
                     masked, mesh.dropped, double(std::filesystem::file_size(ply)) / 1e6,
                     int(std::thread::hardware_concurrency()));
  // The accuracy is of the file a user gets.
  const PlyData read = readPly(ply);
  for (const Eigen::Vector3f& v : read.vertices)
    run.vertices.insert(run.vertices.end(), {v.x(), v.y(), v.z()});
  for (const auto& f : read.faces) run.faces.insert(run.faces.end(), f.begin(), f.end());
  return run;
}

MeshRun runTsdf(const std::filesystem::path& dir, double voxel_mm) {
  std::vector<DepthPatch> patches = readMergeViews(dir, false);
  const CameraIntrinsics camera = patches.front().camera().intrinsics();
  std::vector<DepthView> views;
  for (const DepthPatch& p : patches) {
    DepthView view{{p.depth().data(), p.depth().data() + p.depth().size()}, {}};
    const Eigen::Matrix4d m = p.pose().inverse().matrix();
    for (int i = 0; i < 16; ++i) view.world_to_camera[std::size_t(i)] = m(i / 4, i % 4);
    views.push_back(std::move(view));
  }
  patches.clear();
  return open3dTsdf(std::move(views), camera, voxel_mm, kTruncationVoxels * voxel_mm);
}

// Every view's points with our grid normals (normals.h, facing the camera, so outward), world
// frame: the union of the aligned views, as a user hands it to Poisson.
MeshRun runPoisson(const std::filesystem::path& dir, int depth) {
  std::vector<float> points, normals;
  for (const DepthPatch& p : readMergeViews(dir, false)) {
    const NormalMap n = pointNormals(p, {}, 0);
    const Eigen::Matrix3f r = p.pose().rotation.cast<float>();
    for (int v = 0; v < p.height(); ++v)
      for (int u = 0; u < p.width(); ++u) {
        if (!p.valid(u, v) || !n.valid(u, v)) continue;
        const Eigen::Vector3d x = p.worldPoint(u, v);
        const Eigen::Vector3f m = r * n(u, v);
        points.insert(points.end(), {float(x.x()), float(x.y()), float(x.z())});
        normals.insert(normals.end(), {m.x(), m.y(), m.z()});
      }
  }
  return open3dPoisson(std::move(points), std::move(normals), depth, kTrimQuantile);
}

}  // namespace

// Poisson's octree spans the points' bounding box (about 300 mm of table, the views' union) times
// 1.1: depth 10 makes a cell of about 0.3 mm, 2.5 footprints, and 11 one of about 0.15 mm.
const std::vector<MergeMethod>& mergeMethods() {
  static const std::vector<MergeMethod> methods = {
      {"ours", ""},
      {"tsdf-0.2", "Open3D ScalableTSDFVolume, 0.2 mm voxels, 0.8 mm truncation"},
      {"tsdf-0.1", "Open3D ScalableTSDFVolume, 0.1 mm voxels, 0.4 mm truncation"},
      {"poisson-10", "Open3D screened Poisson, depth 10, 1% density trim"},
      {"poisson-11", "Open3D screened Poisson, depth 11, 1% density trim"},
  };
  return methods;
}

void runMergeMethod(const std::string& name, const std::filesystem::path& dir,
                    const std::filesystem::path& out) {
  MeshRun run;
  if (name == "ours")
    run = runOurs(dir);
  else if (name == "tsdf-0.2")
    run = runTsdf(dir, 0.2);
  else if (name == "tsdf-0.1")
    run = runTsdf(dir, 0.1);
  else if (name == "poisson-10")
    run = runPoisson(dir, 10);
  else if (name == "poisson-11")
    run = runPoisson(dir, 11);
  else
    throw std::invalid_argument("unknown merge method \"" + name + "\"");
  const MeshAccuracy a =
      meshAccuracy(run.vertices, run.faces, truthSamples(dir), sim::namedScene("part"));
  std::ofstream file(out);
  file << "ms " << run.ms << "\ninput_rss_kb " << run.input_rss_kb << "\npeak_rss_kb "
       << run.peak_rss_kb << "\nvertices " << run.vertices.size() / 3 << "\ntriangles "
       << run.faces.size() / 3 << "\nchamfer_um " << a.chamfer_um() << "\nhausdorff_um "
       << a.hausdorff_um() << "\nto_truth_mean_um " << a.to_truth_mean_um << "\nto_truth_max_um "
       << a.to_truth_max_um << "\nfrom_truth_mean_um " << a.from_truth_mean_um
       << "\nfrom_truth_max_um " << a.from_truth_max_um << "\nnotes " << run.notes << '\n';
  if (!file) throw std::runtime_error("cannot write " + out.string());
}

std::map<std::string, std::string> readMethodResults(const std::filesystem::path& out) {
  std::ifstream file(out);
  std::map<std::string, std::string> results;
  for (std::string line; std::getline(file, line);) {
    const std::size_t space = line.find(' ');
    if (space != std::string::npos) results[line.substr(0, space)] = line.substr(space + 1);
  }
  if (results.empty()) throw std::runtime_error(out.string() + ": no results in it");
  return results;
}

}  // namespace gridscan::bench

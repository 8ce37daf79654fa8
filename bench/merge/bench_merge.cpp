// Bench suite `merge`, in two halves. The merge (merge_rows.h): overlap removal, the merged mesh
// and its PLY against Open3D's TSDF and screened Poisson on 8 aligned views, each in a process of
// its own (this binary started again with --merge-method), with time, peak RSS, triangles and
// Chamfer and Hausdorff distances to the truth. And pairwise alignment
// (pipeline/registration/icp.h): ICP of views 1 (source)
// and 0 (target) of the simulator's `part` turntable, 45 degrees apart, true depth plus 0.025 mm
// of Gaussian noise per pixel (the decoder's depth noise, docs/decoding.md), from one start 5
// degrees and 20 mm off (turned about the overlap's centroid; tests/pipeline/icp_pair.h), ours
// against Open3D point-to-plane ICP at full resolution and on every 4th pixel of every 4th row,
// and OpenCV rgbd ICPOdometry, each with its time and final error against the simulator's truth.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/merge/merge_methods.h"
#include "bench/merge/merge_rows.h"
#include "bench/merge/peers.h"
#include "bench/report.h"
#include "bench/timing.h"
#include "pipeline/registration/icp.h"
#include "tests/pipeline/icp_pair.h"

namespace gridscan::bench {
namespace {

// The hidden mode: `bench_merge --merge-method METHOD DIR OUT` runs one merge method.
constexpr const char* kMethodFlag = "--merge-method";

constexpr int kRounds = 7;  // ours: tens of ms a run, interleaved
constexpr double kSigma = 0.025;

Matrix4 toMatrix(const Pose& pose) {
  Matrix4 m{};
  const Eigen::Matrix4d e = pose.matrix();
  for (int i = 0; i < 16; ++i) m[std::size_t(i)] = e(i / 4, i % 4);
  return m;
}

Pose fromMatrix(const Matrix4& m) {
  Pose pose;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.rotation(r, c) = m[std::size_t(4 * r + c)];
    pose.translation(r) = m[std::size_t(4 * r + 3)];
  }
  return pose;
}

// The valid points of every `step`-th pixel of every `step`-th row, 3 floats each, camera frame.
std::vector<float> points(const DepthPatch& patch, int step) {
  std::vector<float> xyz;
  for (int v = 0; v < patch.height(); v += step)
    for (int u = 0; u < patch.width(); u += step)
      if (patch.valid(u, v)) {
        const Eigen::Vector3f p = patch.point(u, v);
        xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
      }
  return xyz;
}

std::string errorText(const PoseError& e) {
  return format("error %.2e deg, %.2e mm RMS over the overlap, %.2e mm at the camera centre",
                e.degrees, e.rms_mm, e.centre_mm);
}

int run(const char* out_path) {
  Report report("merge");
  const PartPair& pair = partPair();
  const DepthPatch source = noisy(pair.source.depth, kSigma, 1);
  const DepthPatch target = noisy(pair.target.depth, kSigma, 2);
  const Pose start = farStart(pair);
  const std::string input = format(
      "part views 1 onto 0, true depth + %.3f mm noise, start 5 deg and 20 mm off (%.1f "
      "mm RMS over the overlap)",
      kSigma, poseError(start, pair.truth, pair.overlap).rms_mm);

  // ---- Ours ----
  const IcpOptions one{.threads = 1}, two{.threads = 2};
  IcpPyramid source_pyramid, target_pyramid;
  const std::vector<Timing> pyramid_ms =
      interleaved(kRounds, {[&] { source_pyramid = icpPyramid(source, one); },
                            [&] { target_pyramid = icpPyramid(target, two); }});
  IcpResult ours;
  const std::vector<Timing> align_ms =
      interleaved(kRounds, {[&] { ours = alignPair(source_pyramid, target_pyramid, start, one); },
                            [&] { ours = alignPair(source_pyramid, target_pyramid, start, two); }});
  if (!ours.converged()) throw std::runtime_error("our ICP failed: " + ours.message);
  const PoseError our_error = poseError(*ours.source_to_target, pair.truth, pair.overlap);
  // Our coarse levels alone (finest = every 2nd pixel of every 2nd row): the setting to compare
  // with Open3D on a subsampled cloud.
  IcpOptions coarse = two;
  coarse.finest_level = 1;
  IcpResult ours_coarse;
  const double coarse_ms =
      interleaved(kRounds, {[&] {
                    ours_coarse = alignPair(source_pyramid, target_pyramid, start, coarse);
                  }})[0]
          .wall_ms;
  if (!ours_coarse.converged())
    throw std::runtime_error("our ICP (coarse) failed: " + ours_coarse.message);
  const PoseError coarse_error = poseError(*ours_coarse.source_to_target, pair.truth, pair.overlap);

  // ---- The peers ----
  const std::vector<float> source_points = points(source, 1), target_points = points(target, 1);
  const std::vector<float> source_sub = points(source, 4), target_sub = points(target, 4);
  Matrix4 full_result{}, sub_result{}, cv_result{};
  int o3d_threads = 0, cv_threads = 0;
  // Open3D's single scale needs a correspondence distance that reaches the start's error.
  const double o3d_distance = 30;
  const double full_ms = open3dPointToPlane(source_points, target_points, o3d_distance,
                                            toMatrix(start), 1, full_result, o3d_threads);
  const double sub_ms = open3dPointToPlane(source_sub, target_sub, o3d_distance, toMatrix(start), 3,
                                           sub_result, o3d_threads);
  std::vector<float> source_depth(source.depth().data(),
                                  source.depth().data() + source.depth().size());
  std::vector<float> target_depth(target.depth().data(),
                                  target.depth().data() + target.depth().size());
  // The plumbing's check: Open3D on the subsampled clouds from the truth stays there.
  Matrix4 from_truth{};
  open3dPointToPlane(source_sub, target_sub, 1.0, toMatrix(pair.truth), 1, from_truth, o3d_threads);
  const PoseError truth_error = poseError(fromMatrix(from_truth), pair.truth, pair.overlap);
  bool cv_converged = false;
  const double cv_ms = opencvIcpOdometry(source_depth, target_depth, source.camera().intrinsics(),
                                         toMatrix(start), 5, cv_result, cv_converged, cv_threads);
  const PoseError full_error = poseError(fromMatrix(full_result), pair.truth, pair.overlap);
  const PoseError sub_error = poseError(fromMatrix(sub_result), pair.truth, pair.overlap);
  const PoseError cv_error = poseError(fromMatrix(cv_result), pair.truth, pair.overlap);

  const double fastest_peer = std::min({full_ms, sub_ms, cv_ms});
  const double best_peer_error = std::min({full_error.rms_mm, sub_error.rms_mm, cv_error.rms_mm});
  const std::string ours_text = format(
      "%s; ours: %d iterations over 4 levels, %zu correspondences, rms %.4f mm, %s", input.c_str(),
      ours.iterations, ours.correspondences, ours.rms, errorText(our_error).c_str());
  const std::string goal_text = format(
      "goal (at least 10x faster than the fastest peer, %.0f ms, with a lower error): %s",
      fastest_peer,
      goal(align_ms[1].wall_ms * 10 <= fastest_peer && our_error.rms_mm < best_peer_error).c_str());
  report.add({"icp_2_threads_vs_open3d_full", align_ms[1].wall_ms, "ms",
              format("Open3D RegistrationICP point-to-plane, full resolution (%zu points), max "
                     "distance %.0f mm, %d threads",
                     source_points.size() / 3, o3d_distance, o3d_threads),
              full_ms, ours_text + "; Open3D: " + errorText(full_error) + "; " + goal_text});
  report.add({"icp_2_threads_vs_open3d_every_4th_pixel", align_ms[1].wall_ms, "ms",
              format("Open3D RegistrationICP point-to-plane, every 4th pixel of every 4th row "
                     "(%zu points), max distance %.0f mm",
                     source_sub.size() / 3, o3d_distance),
              sub_ms,
              "Open3D: " + errorText(sub_error) +
                  "; from the truth (max distance 1 mm) it ends at " + errorText(truth_error)});
  report.add({"icp_2_threads_vs_opencv_icp_odometry", align_ms[1].wall_ms, "ms",
              format("OpenCV rgbd ICPOdometry, default levels and point fraction (%d threads)",
                     cv_threads),
              cv_ms,
              format("OpenCV (compute() returned %s, pinhole without distortion): %s",
                     cv_converged ? "true" : "false", errorText(cv_error).c_str())});
  report.add({"icp_1_thread", align_ms[0].wall_ms, "ms", "OpenCV rgbd ICPOdometry", cv_ms,
              format("ours on 1 thread, %.1f ms of CPU", align_ms[0].cpu_ms)});
  report.add({"icp_finest_level_1_2_threads", coarse_ms, "ms",
              "Open3D RegistrationICP point-to-plane, every 4th pixel of every 4th row", sub_ms,
              "ours without level 0 (finest: every 2nd pixel of every 2nd row): " +
                  errorText(coarse_error)});
  report.add({"icp_error_rms_over_overlap", our_error.rms_mm, "mm",
              "the best peer's (Open3D or OpenCV)", best_peer_error,
              format("ours %.2e, Open3D full %.2e, Open3D every 4th %.2e, OpenCV %.2e mm",
                     our_error.rms_mm, full_error.rms_mm, sub_error.rms_mm, cv_error.rms_mm)});
  report.add(
      {"icp_error_rotation", our_error.degrees, "deg", "OpenCV rgbd ICPOdometry", cv_error.degrees,
       format("Open3D full %.2e deg, every 4th %.2e deg", full_error.degrees, sub_error.degrees)});
  report.add({"icp_pyramid_per_patch", pyramid_ms[1].wall_ms, "ms", "", std::nullopt,
              format("icpPyramid on 2 threads (%.1f ms on 1): 4 levels with point normals, built "
                     "once per patch for all its pairs; not in the ICP times above, as the peers' "
                     "normals are not in theirs",
                     pyramid_ms[0].wall_ms)});
  addMergeRows(report, std::filesystem::read_symlink("/proc/self/exe").c_str(), kMethodFlag);
  report.write(out_path);
  return 0;
}

}  // namespace
}  // namespace gridscan::bench

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == gridscan::bench::kMethodFlag) {
    if (argc != 5) {
      std::fprintf(stderr, "usage: bench_merge %s METHOD DIR OUT\n", argv[1]);
      return 2;
    }
    try {
      gridscan::bench::runMergeMethod(argv[2], argv[3], argv[4]);
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_merge %s: %s\n", argv[2], e.what());
      return 1;
    }
  }
  return gridscan::bench::suiteMain(argc, argv, "bench_merge", gridscan::bench::run);
}

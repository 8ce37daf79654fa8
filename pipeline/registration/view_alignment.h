// All the views of a scan aligned at once: pairs chosen from the pose guesses, each aligned by ICP
// (icp.h), the converged ones joined in a pose graph (pose_graph.h) and solved, the poses written
// back. Built in gridscan_alignment with the pose graph (Ceres).
//
// The pairs: each view to the one before (source k, target k - 1), the last to the first for a
// turntable, and any other pair whose guessed overlap reaches min_guessed_overlap, so that the
// graph checks each consecutive pair against a longer way round.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/registration/icp.h"
#include "pipeline/registration/pose_graph.h"

namespace gridscan {

struct ViewAlignmentOptions {
  // For every pair and for the pyramids; icp.threads is the alignment's thread count.
  IcpOptions icp{};
  // Whether the last view is aligned to the first (a turntable's full turn).
  bool loop = true;
  // A pair beyond the consecutive ones and the loop is aligned when this fraction of the source's
  // points, on the pyramid's coarsest level, moved by the guesses into the target camera, land on
  // a target pixel whose depth is within guessed_overlap_distance (mm) of theirs. Off (above 1)
  // unless asked: on the `part` turntable the table makes every pair of views overlap by 0.1 to
  // 0.6 by this test (the consecutive ones by 0.48 to 0.71), and ICP on views 90 degrees or more
  // apart mostly ran out of its 30 finest-level steps (docs/registration.md).
  double min_guessed_overlap = 2;
  double guessed_overlap_distance = 10;
  // ICP's information matrix is J^T W J for unit residual noise; an edge's information is it over
  // the pair's RMS residual squared, the per-residual variance that both views' noise make
  // (docs/registration.md). This floor (mm) keeps a noise-free pair's weight finite.
  double min_residual_sigma = 1e-3;
  PoseGraphOptions graph{};
  // Called after each pair's ICP with (pairs done, pairs in all).
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct AlignedPair {
  std::size_t source = 0, target = 0;  // indices into the patches
  int source_view = 0, target_view = 0;
  const char* why = "";        // "consecutive", "loop" or "overlap"
  double guessed_overlap = 0;  // the fraction above, at the guesses
  IcpResult icp;
  // The source's valid points' centroid (camera frame): the edge reports its mm residual there.
  Eigen::Vector3d source_centroid = Eigen::Vector3d::Zero();
  // The pair's edge in the graph (an index into ViewAlignment::graph.edges), or -1 when ICP
  // failed (icp.message says why).
  int edge = -1;
};

struct ViewAlignment {
  std::vector<AlignedPair> pairs;
  PoseGraphResult graph;
};

// Aligns `patches` (at least 2; their poses the guesses, camera_to_world) and writes the solved
// poses into them; the fixed view (options.graph.fixed_view, by metadata view number, or the first
// patch) keeps its guess. gridscan::Error for invalid options, for patches whose view numbers
// repeat, and when the converged pairs leave views cut off (naming them and every failed pair's
// reason); the patches then keep their guesses.
ViewAlignment alignViews(std::vector<DepthPatch>& patches, const ViewAlignmentOptions& options);

// alignViews's graph for pairs whose ICP has already run (a chain that aligned each view as it
// came): source, target, their views, icp and source_centroid set; edge is set here. The poses of
// `patches` are the start where no converged pair reaches a view. The same errors.
ViewAlignment solveAlignedPairs(std::vector<DepthPatch>& patches, std::vector<AlignedPair> pairs,
                                const ViewAlignmentOptions& options);

}  // namespace gridscan

// The inputs of the merge half of bench suite `merge`: the simulator's `part` turntable, 8 views at
// their true poses, on the default rig with its lens distortion set to zero (Open3D's pinhole
// camera has none, so its TSDF takes the same depth exactly), true depth plus Gaussian noise of
// the decoder's noise floor along each pixel's ray. Written once as .gsp files into a directory,
// where every method's process reads the same bytes, and the noise-free truth beside them.
#pragma once

#include <filesystem>
#include <vector>

#include "pipeline/core/depth_patch.h"

namespace gridscan::bench {

inline constexpr int kMergeViews = 8;
// docs/decoding.md measures 24.6 um RMS on sphere-on-plane; the ICP half uses the same.
inline constexpr double kMergeSigma = 0.025;

// Writes view-<k>.gsp (noisy) and truth-<k>.gsp (noise-free) for k = 0..7 into `dir`.
void writeMergeViews(const std::filesystem::path& dir);

// The noisy views (`truth` false) or the noise-free ones, in view order.
std::vector<DepthPatch> readMergeViews(const std::filesystem::path& dir, bool truth);

// The truth samples that the accuracy measures against: every 2nd pixel of every 2nd row of the
// noise-free views, world frame, 3 floats a point.
std::vector<float> truthSamples(const std::filesystem::path& dir);

}  // namespace gridscan::bench

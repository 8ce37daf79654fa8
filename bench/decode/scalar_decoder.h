// The scalar baseline of bench suite `decode`: the textbook decoder of the same frames, written
// the plain way (one pixel at a time, std::atan2 per phase, heterodyne unwrapping, pinhole
// triangulation) and compiled with the project's default flags, so the suite can say how much the
// row-pass design and the vectorised loops of FringeDecoder buy over it.
#pragma once

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/rig_model.h"
#include "pipeline/decode/decode_options.h"
#include "pipeline/decode/frame_set.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::bench {

// Per pixel: for each frequency S = sum I_n sin delta_n, C = sum I_n cos delta_n, phase =
// std::atan2(S, C), A = mean I_n, B = 2/N sqrt(S^2 + C^2) (A and B averaged over the frequencies);
// the same masks as DecodeOptions (saturated, dark, low modulation); heterodyne unwrapping of
// three ascending periods (20, 22, 24 -> beats 220, 264 -> 1320) coarse to fine, each level's
// coordinates averaged with weights 1/P^2 and checked against the mean to within
// max_period_residual of their period; then the camera ray (the CameraModel's ray table) meets
// the projector column through the projector's pinhole model, its distortion ignored.
// Heterodyne sequences of vertical fringes with exactly three periods and 8-bit frames only.
class ScalarDecoder {
 public:
  ScalarDecoder(const RigModel& rig, const PatternSequence& sequence, DecodeOptions options = {});
  // Depth (NaN where no point), confidence B and texture A, as FringeDecoder gives.
  DepthPatch decode(const FrameSet& frames) const;

 private:
  RigModel rig_;
  PatternSequence sequence_;
  DecodeOptions options_;
  int frame_of_[3][64] = {};  // [frequency][step] -> frame index
};

}  // namespace gridscan::bench

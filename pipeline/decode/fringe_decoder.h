// FringeDecoder: a FrameSet of phase-shift fringe images to a DepthPatch.
//
// Per camera pixel, in one pass over the rows (row buffers only, nothing smoothed or interpolated
// across pixels, so depth edges stay as sharp as the pixels):
//   1. For each frequency (and axis), N-step least squares: with I_n the N samples and
//      delta_n = 2 pi n / N, S = sum I_n sin delta_n, C = sum I_n cos delta_n, the wrapped phase is
//      atan2(S, C), the background A = mean I_n and the modulation B = 2/N sqrt(S^2 + C^2).
//   2. Masks (DecodeOptions): saturated, dark, low modulation.
//   3. Temporal unwrapping to the absolute projector coordinate: heterodyne (beat phases, coarse to
//      fine), number-theoretic (integer fringe orders from the pairwise phase differences) or Gray
//      code (the complementary bit covers the period edges). Each frequency's unwrapped coordinate
//      must agree with the combined one (a weighted mean, weights 1/period^2), else the pixel is
//      kInconsistent.
//   4. Triangulation through the RigModel, exact under both lenses' distortion: with vertical
//      fringes, the camera ray meets the projector's column u_p (a curved surface under the
//      projector's distortion), solved per pixel by Newton along the pixel's epipolar line from
//      the ray table and rig constants (step count chosen in the constructor); with both
//      orientations, the point of the epipolar line nearest to (u_p, v_p) in the projector's image.
// The patch has depth (NaN where not kValid), confidence = B (the RMS over the frequencies) and
// texture = A (the mean), in DN of the camera's scale, and metadata from the frame set.
#pragma once

#include <memory>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/rig_model.h"
#include "pipeline/decode/decode_options.h"
#include "pipeline/decode/frame_set.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan {

// The decoder's intermediate results, for diagnostics and tests.
struct DecodeMaps {
  // Wrapped phase in [-pi, pi) of each phase frequency, in the sequence's order (for kBoth: the
  // vertical fringes' frequencies, then the horizontal ones').
  std::vector<Grid<float>> wrapped_phase;
  Grid<float> projector_u;  // absolute projector coordinates; NaN where not decoded (projector_v
  Grid<float> projector_v;  // only with horizontal fringes)
  Grid<DecodeStatus> status;
};

class FringeDecoder {
 public:
  // Validates the rig and the options and precomputes the per-pixel triangulation coefficients
  // (gridscan::Error on a bad rig, options or a sequence whose size is not the projector's).
  FringeDecoder(const RigModel& rig, const PatternSequence& sequence, DecodeOptions options = {});
  ~FringeDecoder();
  FringeDecoder(FringeDecoder&&) noexcept;
  FringeDecoder& operator=(FringeDecoder&&) noexcept;

  // Throws gridscan::Error when the frame set is invalid, its sequence is not this decoder's or
  // its frames are not the camera's size. `maps`, when given, is filled as well.
  DepthPatch decode(const FrameSet& frames, DecodeMaps* maps = nullptr) const;
  // The same into `patch`, which must be of the rig's camera; its grids (and those of `maps`)
  // are reused when they have the right size, so a stream of frame sets decodes without
  // allocating (fresh memory costs page faults, about a fifth of a decode).
  void decode(const FrameSet& frames, DepthPatch& patch, DecodeMaps* maps = nullptr) const;

  const RigModel& rig() const;
  const PatternSequence& sequence() const;
  const DecodeOptions& options() const;

  struct State;  // defined in fringe_decoder.cpp

 private:
  std::unique_ptr<State> state_;
};

}  // namespace gridscan

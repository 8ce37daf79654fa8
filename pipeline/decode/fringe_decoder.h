// FringeDecoder: a FrameSet of phase-shift fringe images to a DepthPatch, pixel by pixel (nothing
// is smoothed across pixels): N-step phase, masks, temporal unwrapping, triangulation through the
// RigModel under both lenses' distortion. docs/decoding.md has the maths.
//
// The patch: depth in mm (NaN where the status is not kValid), confidence = fringe modulation B
// (RMS over the frequencies) and texture = mean intensity A (mean over the frequencies), both in
// DN of the camera's scale; pose identity (the camera frame); the frame set's metadata, with
// `pattern` the sequence's text.
//
// A decoder is immutable once made: any number of threads may call decode() at once, each with its
// own patch and maps. DecodeOptions::threads is how many threads one decode uses.
#pragma once

#include <memory>
#include <string>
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
  // The same into `patch`, which must be of the rig's camera (else gridscan::Error); its grids (and
  // those of `maps`) are reused when they have the right size, so a stream of frame sets decodes
  // without allocating.
  void decode(const FrameSet& frames, DepthPatch& patch, DecodeMaps* maps = nullptr) const;
  // Either, with the pixels per status as well (the fast path counts them as it decodes).
  DepthPatch decode(const FrameSet& frames, DecodeCounts& counts, DecodeMaps* maps = nullptr) const;
  void decode(const FrameSet& frames, DepthPatch& patch, DecodeCounts& counts,
              DecodeMaps* maps = nullptr) const;

  const RigModel& rig() const;
  const PatternSequence& sequence() const;
  const DecodeOptions& options() const;
  // The SIMD target that decodes without DecodeMaps ("avx2", "sse4", ...; DecodeOptions::target).
  std::string target() const;

  struct State;  // defined in fringe_decoder.cpp

 private:
  std::unique_ptr<State> state_;
};

// The kernel's SIMD targets in this build, best first ("avx3", "avx2", "sse4", "scalar" on x86-64;
// "neon", "scalar" on aarch64), and those of them that this CPU runs.
std::vector<std::string> decodeTargets();
std::vector<std::string> runnableDecodeTargets();

}  // namespace gridscan

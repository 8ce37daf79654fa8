// Shared set-up of the decoder tests: the simulated rig, a scene's frames, the noise model's
// prediction of the phase error, and bitwise comparison of decoded grids.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "pipeline/decode/fringe_decoder.h"
#include "sim/frame_set_render.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"
#include "tests/support/same_bits.h"

namespace gridscan::testing {

// A sequence whose drive levels pre-compensate the rig's true projector gamma.
inline PatternSequence compensatedSequence(const sim::RigSpec& rig, PatternSpec spec = {}) {
  spec.gamma = rig.projector.gamma;
  return PatternSequence(spec);
}

// The default rig with camera rows `width` pixels wide, the view kept centred.
inline sim::RigSpec rigOfWidth(int width, int bit_depth) {
  sim::RigSpec rig;
  rig.camera.bit_depth = bit_depth;
  rig.camera.intrinsics.cx -= (rig.camera.intrinsics.width - width) / 2.0;
  rig.camera.intrinsics.width = width;
  return rig;
}

// The variance of one sample (DN^2) of mean `mean_dn` under the simulator's noise model
// (docs/simulator.md): shot noise of the electrons, read noise, and the camera's rounding to whole
// DN (1/12).
inline double sampleVariance(const sim::RigSpec& rig, double mean_dn) {
  const double dn_per_e =
      rig.camera.gain * ((1 << rig.camera.bit_depth) - 1) / rig.camera.full_well_e;
  const double read = rig.camera.read_noise_e * dn_per_e;
  return (rig.camera.shot_noise ? dn_per_e * mean_dn : 0.0) + read * read + 1.0 / 12;
}

// The N-step least-squares phase floor at one pixel: sigma_phi^2 = 2 sigma^2 / (N B^2), sigma^2
// the sample variance at the pixel's mean intensity A.
inline double phaseVariance(const sim::RigSpec& rig, int steps, double background,
                            double modulation) {
  return 2 * sampleVariance(rig, background) / (steps * modulation * modulation);
}

// The wrapped difference of two phases, in [-pi, pi).
inline double phaseDifference(double a, double b) {
  return std::remainder(a - b, 2 * M_PI);
}

// The first frequency's wrapped-phase error against the truth and the floor predicted for it, as
// RMS over the pixels valid in both decode and truth.
struct PhaseError {
  double rms = 0, floor = 0;
  std::size_t pixels = 0;
};

inline PhaseError phaseError(const sim::RigSpec& rig, const sim::ViewRenderer& view,
                             const PatternSequence& sequence, std::uint64_t seed) {
  const FringeDecoder decoder(rig.model(), sequence, {.threads = 0});
  DecodeMaps maps;
  const DepthPatch patch = decoder.decode(sim::renderFrameSet(view, sequence, seed), &maps);
  const double period = sequence.spec().periods[0];
  double error2 = 0, floor2 = 0;
  PhaseError e;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      if (!patch.valid(u, v) || !view.truth().valid(u, v)) continue;
      const double truth = 2 * M_PI * view.truth().projector_u(u, v) / period;
      const double d = phaseDifference(maps.wrapped_phase[0](u, v), truth);
      error2 += d * d;
      floor2 += phaseVariance(rig, sequence.spec().steps, (*patch.texture())(u, v),
                              (*patch.confidence())(u, v));
      ++e.pixels;
    }
  e.rms = std::sqrt(error2 / double(e.pixels));
  e.floor = std::sqrt(floor2 / double(e.pixels));
  return e;
}

}  // namespace gridscan::testing

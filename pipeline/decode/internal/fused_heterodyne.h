// The decoder's one-pass AVX-512 kernel for its usual sequences (internal to pipeline/decode):
// heterodyne unwrapping of vertical fringes, 3 to 8 steps at 2 to 4 frequencies, without
// DecodeMaps. A camera row's frame rows go straight to the patch's depth, texture and confidence
// rows, which are FringeDecoder's row passes' results: texture and confidence to the bit, depth to
// within a few ulps. The row passes take every other decode. docs/decoding.md says how it works.
#pragma once

#include "pipeline/decode/internal/phase_shift.h"
#include "pipeline/decode/internal/projector_triangulation.h"
#include "pipeline/decode/internal/temporal_unwrap.h"

namespace gridscan::detail {

// What a row needs besides its samples; the pointers are borrowed from the decoder, which outlives
// the calls.
struct FusedHeterodyne {
  const HeterodynePlan* plan;
  const ProjectorTriangulation::Constants* triangulation;
  int newton_steps;  // ProjectorTriangulation::columnSteps()
  MaskThresholds mask;
  float extent_u;  // projector columns
  int steps, frequencies;
};

// Whether this build has the kernel and this CPU runs it: it is built for AVX-512 (x86-64-v4) only.
bool fusedHeterodyneAvailable();

// Whether fusedHeterodyneRow takes N steps at F frequencies.
bool fusedHeterodyneSupports(int steps, int frequencies);

// One camera row of `width` pixels: `samples` holds its F * N frame rows (frequency-major, step
// order), `rx` and `ry` the row of the camera's ray table; writes depth (mm, NaN where the pixel
// has none), texture (A) and confidence (B) for every pixel. Call only when
// fusedHeterodyneAvailable() and fusedHeterodyneSupports(f.steps, f.frequencies); a build without
// the kernel throws gridscan::Error.
void fusedHeterodyneRow(const FusedHeterodyne& f, const std::uint8_t* const* samples,
                        const float* rx, const float* ry, int width, float* depth, float* texture,
                        float* confidence);
void fusedHeterodyneRow(const FusedHeterodyne& f, const std::uint16_t* const* samples,
                        const float* rx, const float* ry, int width, float* depth, float* texture,
                        float* confidence);

// The AVX-512 builds of the kernel (fused_heterodyne_kernel.cpp), which fusedHeterodyneRow calls.
void fusedHeterodyneRowX86V4(const FusedHeterodyne& f, const std::uint8_t* const* samples,
                             const float* rx, const float* ry, int width, float* depth,
                             float* texture, float* confidence);
void fusedHeterodyneRowX86V4(const FusedHeterodyne& f, const std::uint16_t* const* samples,
                             const float* rx, const float* ry, int width, float* depth,
                             float* texture, float* confidence);

}  // namespace gridscan::detail

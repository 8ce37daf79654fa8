// The decoder's one-pass path for its usual sequences (internal to pipeline/decode): heterodyne
// unwrapping of vertical fringes, 3 to 8 steps at 2 to 4 frequencies, without DecodeMaps. A row is
// decoded 16 pixels at a time in explicit vectors (simd.h) from its 8- or 16-bit frame rows
// (widened in registers) straight to the patch's depth, texture and confidence: the N-step sums and
// the masks, and only where the masks leave a pixel the atan2s, the unwrapping and the
// triangulation; 8-bit frames in 4 steps take their sums 32 pixels at a time in 16-bit integers,
// which hold the float sums' exact values. It computes what the row passes of FringeDecoder
// compute with the same expressions: texture and confidence to the bit, depth to a few ulps (GCC
// contracts to FMA differently in the two builds). The row passes remain for every other sequence,
// for DecodeMaps and for CPUs without AVX-512.
#pragma once

#include "pipeline/decode/internal/phase_shift.h"
#include "pipeline/decode/internal/projector_triangulation.h"
#include "pipeline/decode/internal/temporal_unwrap.h"

namespace gridscan::detail {

// What a row needs besides its samples; the pointers are borrowed from the decoder.
struct FusedHeterodyne {
  const HeterodynePlan* plan;
  const ProjectorTriangulation::Constants* triangulation;
  int newton_steps;  // ProjectorTriangulation::columnSteps()
  MaskThresholds mask;
  float extent_u;  // projector columns
  int steps, frequencies;
};

// Whether this build and CPU have the kernel: it is built for AVX-512 (x86-64-v4) only. Built for
// AVX2, GCC 12 split its 16-lane masks lane by lane, and an SSE2 build was not timed, so other CPUs
// take the row passes.
bool fusedHeterodyneAvailable();

// Whether fusedHeterodyneRow takes N steps at F frequencies.
bool fusedHeterodyneSupports(int steps, int frequencies);

// One camera row: `samples` holds its F * N frame rows (frequency-major, step order), `rx` and
// `ry` the row of the camera's ray table. Only when fusedHeterodyneAvailable().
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

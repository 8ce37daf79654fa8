// The decoder's kernel (internal to pipeline/decode), one Highway source for every SIMD target,
// chosen at run time: heterodyne and number-theoretic unwrapping at 2 to 4 frequencies and the Gray
// code with one, of vertical fringes or of both orientations, 3 to 8 steps, 8- or 16-bit samples. A
// camera row's frame rows go straight to the patch's depth, texture and confidence rows, through
// the per-pixel templates that the row passes use (*.inc), so it gives their results.
// docs/decoding.md says how it works.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/decode/internal/phase_shift.h"
#include "pipeline/decode/internal/projector_triangulation.h"
#include "pipeline/decode/internal/temporal_unwrap.h"

namespace gridscan::detail {

// What a row needs besides its samples; the pointers are borrowed from the decoder, which outlives
// the calls.
struct KernelPlan {
  int axes;                         // 1: vertical fringes (kU); 2: both orientations, kU then kV
  const TemporalUnwrap* unwrap[2];  // per axis
  float extent[2];                  // per axis: projector columns, rows
  int gray_frames[2];               // per axis: the Gray code's G + 1, else 0
  const ProjectorTriangulation::Constants* triangulation;
  int newton_steps;  // ProjectorTriangulation::columnSteps() for one axis, pixelSteps() for two
  MaskThresholds mask;
  int steps, frequencies;  // per axis
};

// The most phase frequencies (per axis) and Gray bits the kernel takes.
constexpr int kMaxKernelFrequencies = 4;
constexpr int kMaxKernelGrayBits = 15;

// Whether the kernel takes an axis of N `steps` that `unwrap` unwraps.
bool kernelSupports(const TemporalUnwrap& unwrap, int steps);

// A kernel target: its index in the dispatch tables, or kBestTarget for Highway's own choice.
constexpr int kBestTarget = -1;

// The targets of this build (names as in decodeTargets(), best first), and those this CPU runs.
std::vector<std::string> compiledKernelTargets();
std::vector<std::string> runnableKernelTargets();

// The target named `name` ("" = the environment variable GRIDSCAN_DECODE_TARGET, and if that is
// unset or empty the best this CPU runs). gridscan::Error naming `what` (where the name came from)
// for a name that this build does not have or this CPU does not run.
int resolveKernelTarget(std::string_view name, std::string_view what);
std::string kernelTargetName(int target);

// One camera row of `width` pixels: `samples` holds its phase frame rows (axis-major, then
// frequency, then step) and then its Gray frame rows (per axis the G bits, then the complementary
// one), `rx` and `ry`
// the row of the camera's ray table; writes depth (mm, NaN where the pixel has none), texture (A)
// and confidence (B) for every pixel, and when `counts` is not null adds the row's pixels per
// DecodeStatus to counts[status]. Call only when kernelSupports(axis, f.steps) for each axis.
void kernelRow(int target, const KernelPlan& f, const std::uint8_t* const* samples, const float* rx,
               const float* ry, int width, float* depth, float* texture, float* confidence,
               std::size_t* counts);
void kernelRow(int target, const KernelPlan& f, const std::uint16_t* const* samples,
               const float* rx, const float* ry, int width, float* depth, float* texture,
               float* confidence, std::size_t* counts);

}  // namespace gridscan::detail

#include "pipeline/decode/internal/fused_heterodyne.h"

#include "pipeline/core/error.h"

namespace gridscan::detail {

bool fusedHeterodyneAvailable() {
#if defined(GRIDSCAN_FUSED_KERNEL)
  static const bool available = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("x86-64-v4");
  }();
  return available;
#else
  return false;
#endif
}

bool fusedHeterodyneSupports(int steps, int frequencies) {
  return steps >= 3 && steps <= kMaxFusedSteps && frequencies >= 2 && frequencies <= 4;
}

namespace {

#if defined(GRIDSCAN_FUSED_KERNEL)
template <typename T>
void fusedRowOrThrow(const FusedHeterodyne& f, const T* const* samples, const float* rx,
                     const float* ry, int width, float* depth, float* texture, float* confidence) {
  fusedHeterodyneRowX86V4(f, samples, rx, ry, width, depth, texture, confidence);
}
#else
template <typename T>
void fusedRowOrThrow(const FusedHeterodyne&, const T* const*, const float*, const float*, int,
                     float*, float*, float*) {
  throw Error("decode: the fused kernel is not in this build (fusedHeterodyneAvailable is false)");
}
#endif

}  // namespace

void fusedHeterodyneRow(const FusedHeterodyne& f, const std::uint8_t* const* samples,
                        const float* rx, const float* ry, int width, float* depth, float* texture,
                        float* confidence) {
  fusedRowOrThrow(f, samples, rx, ry, width, depth, texture, confidence);
}

void fusedHeterodyneRow(const FusedHeterodyne& f, const std::uint16_t* const* samples,
                        const float* rx, const float* ry, int width, float* depth, float* texture,
                        float* confidence) {
  fusedRowOrThrow(f, samples, rx, ry, width, depth, texture, confidence);
}

}  // namespace gridscan::detail

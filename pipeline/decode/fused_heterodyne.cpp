#include "pipeline/decode/fused_heterodyne.h"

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

#if defined(GRIDSCAN_FUSED_KERNEL)
void fusedHeterodyneRow(const FusedHeterodyne& f, const float* const* samples, const float* rx,
                        const float* ry, int width, float* depth, float* texture,
                        float* confidence) {
  fusedHeterodyneRowX86V4(f, samples, rx, ry, width, depth, texture, confidence);
}
#else
void fusedHeterodyneRow(const FusedHeterodyne&, const float* const*, const float*, const float*,
                        int, float*, float*, float*) {
  throw Error("decode: the fused kernel is not in this build (fusedHeterodyneAvailable is false)");
}
#endif

}  // namespace gridscan::detail

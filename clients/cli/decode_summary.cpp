#include "clients/cli/decode_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace gridscan::cli {

void printDecodeSummary(const FringeDecoder& decoder, const DepthPatch& patch,
                        const DecodeCounts& counts) {
  const std::size_t pixels = patch.depth().size();
  std::printf("  decoder      SIMD target %s (Highway; GRIDSCAN_DECODE_TARGET forces one)\n",
              decoder.target().c_str());
  std::printf("  points       %zu valid of %zu pixels, acquisition ratio e = %.3f\n",
              patch.validCount(), pixels, patch.acquisitionRatio());
  const std::array<std::size_t, 6>& n = counts.pixels;
  std::printf(
      "  rejected     saturated %zu, dark %zu, low modulation %zu, inconsistent %zu, out of range "
      "%zu\n",
      n[1], n[2], n[3], n[4], n[5]);
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < pixels; ++i)
    if (!std::isnan(patch.depth()[i])) {
      lo = std::min(lo, patch.depth()[i]);
      hi = std::max(hi, patch.depth()[i]);
    }
  if (patch.validCount() > 0) std::printf("  depth        %.3f .. %.3f mm\n", lo, hi);
}

}  // namespace gridscan::cli

#include "clients/cli/decode_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace gridscan::cli {

std::array<std::size_t, 6> statusCounts(const DecodeMaps& maps) {
  std::array<std::size_t, 6> counts{};
  for (std::size_t i = 0; i < maps.status.size(); ++i) {
    const auto s = std::size_t(maps.status[i]);
    if (s < counts.size()) ++counts[s];
  }
  return counts;
}

void printDecodeSummary(const DepthPatch& patch, const DecodeMaps& maps) {
  const std::size_t pixels = patch.depth().size();
  std::printf("  points       %zu valid of %zu pixels, acquisition ratio e = %.3f\n",
              patch.validCount(), pixels, patch.acquisitionRatio());
  const std::array<std::size_t, 6> n = statusCounts(maps);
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

// The lines `gridscan decode` and `gridscan demo` print about a decoded patch and its stages.
#pragma once

#include <chrono>
#include <cstddef>

#include "pipeline/core/depth_patch.h"
#include "pipeline/decode/fringe_decoder.h"

namespace gridscan::cli {

// Seconds from `start` to now: the stage times both commands print.
inline double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The decoder's SIMD target, valid pixels and the acquisition ratio, the count per status (which
// the decoder's fast path gives, so no DecodeMaps are needed), and the depth range.
void printDecodeSummary(const FringeDecoder& decoder, const DepthPatch& patch,
                        const DecodeCounts& counts);

}  // namespace gridscan::cli

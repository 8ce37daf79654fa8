// The lines `gridscan decode` and `gridscan demo` print about a decoded patch and its stages.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>

#include "pipeline/core/depth_patch.h"
#include "pipeline/decode/fringe_decoder.h"

namespace gridscan::cli {

// Seconds from `start` to now: the stage times both commands print.
inline double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Pixels per DecodeStatus, indexed by its value.
std::array<std::size_t, 6> statusCounts(const DecodeMaps& maps);

// Valid pixels and the acquisition ratio, the count per status, and the depth range.
void printDecodeSummary(const DepthPatch& patch, const DecodeMaps& maps);

}  // namespace gridscan::cli

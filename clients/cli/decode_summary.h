// The lines `gridscan decode` and `gridscan demo` print about a decoded patch.
#pragma once

#include <array>
#include <cstddef>

#include "pipeline/core/depth_patch.h"
#include "pipeline/decode/fringe_decoder.h"

namespace gridscan::cli {

// Pixels per DecodeStatus, indexed by its value.
std::array<std::size_t, 6> statusCounts(const DecodeMaps& maps);

// Valid pixels and the acquisition ratio, the count per status, and the depth range.
void printDecodeSummary(const DepthPatch& patch, const DecodeMaps& maps);

}  // namespace gridscan::cli

// The camera frames of a whole pattern sequence for one view, as the FrameSet a scan records.
#pragma once

#include <cstdint>

#include "pipeline/decode/frame_set.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "sim/view_renderer.h"

namespace gridscan::sim {

// Renders every pattern of `sequence` (pattern k with noise seed `seed` + k), using all cores;
// bit depth and exposure come from the renderer's rig, the view from its pose.
FrameSet renderFrameSet(const ViewRenderer& renderer, const PatternSequence& sequence,
                        std::uint64_t seed = 1);

}  // namespace gridscan::sim

// FrameSet: the raw camera frames of one pattern sequence and what is known about them. It is what
// the decoder reads, what a scan records for offline decoding (io/frame_set_file.h) and what the
// simulator renders.
#pragma once

#include <string_view>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan {

struct FrameSet {
  PatternSequence sequence;
  int bit_depth = 8;  // 8 (Image8 frames) or 9..16 (Image16 frames)
  // One frame per pattern, in the sequence's order.
  std::vector<FrameImage> frames;
  // Scan and view ids, acquisition time, exposure; `pattern` is the sequence's text.
  PatchMetadata metadata;

  int width() const;  // of the first frame; 0 without frames
  int height() const;
  // Throws gridscan::Error naming `what` when the bit depth is out of range, the frame count is
  // not the sequence's, a frame's type does not match the bit depth, a sample exceeds it, or the
  // frames differ in size.
  void validate(std::string_view what) const;
};

}  // namespace gridscan

// Board capture sessions on disk: the input of `gridscan calibrate solve`. A directory holds
//   session.json  {"format": "gridscan-board-session", "version": 1,
//                  "board": {"corners_x": 8, "corners_y": 6, "square_mm": 12},
//                  "views": ["view_00", "view_01", ...]}
//   view_NN/      a frame-set directory (frame_set_file.h) of both fringe orientations, and
//                 white.png, the board under full white, as 8- or 16-bit PNG like the frames
// The board counts inner corners, as OpenCV does. docs/calibration.md is the specification.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/core/grid.h"
#include "pipeline/decode/frame_set.h"

namespace gridscan {

struct BoardGeometry {
  int corners_x = 0;  // inner corners along a row
  int corners_y = 0;
  double square_mm = 0;
};

struct BoardSessionIndex {
  BoardGeometry board;
  std::vector<std::string> views;  // directory names, in capture order
};

// Writes session.json (atomically); the views are written by writeBoardView first, so a session
// is only complete once it has its index.
void writeBoardSessionIndex(const std::filesystem::path& dir, const BoardSessionIndex& index);
// The view's frame set with white.png beside it, staged and renamed into place as one.
void writeBoardView(const std::filesystem::path& dir, const FrameSet& frames,
                    const FrameImage& white,
                    const std::function<void(const std::filesystem::path&)>& extra = {});

// Throws gridscan::Error naming session.json and the field: missing or unknown fields, a board of
// fewer than 2 x 2 corners or a non-positive square, no views, a view name that is not one plain
// directory name or appears twice.
BoardSessionIndex readBoardSessionIndex(const std::filesystem::path& dir);

struct BoardViewFrames {
  FrameSet frames;
  FrameImage white;
};
// One view: its frame set (readFrameSet) and white.png, which must be grayscale of the frames'
// size and PNG depth. Errors name the file.
BoardViewFrames readBoardView(const std::filesystem::path& dir);

}  // namespace gridscan

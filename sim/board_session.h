// A simulated board capture session: a checkerboard held in N poses in front of the rig, as a
// calibration capture takes it. The board stands at the world origin and the rig moves, so the
// session is a Scene whose views are the poses. Per view the camera sees the fringe sequence of
// both orientations and a flat white frame (for board detection); the truth is the board's pose
// and, per inner corner, its camera and projector pixels through both lenses.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "pipeline/core/grid.h"
#include "pipeline/core/pose.h"
#include "pipeline/decode/frame_set.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "sim/rig_spec.h"
#include "sim/scene/albedo.h"
#include "sim/scene/scene.h"

namespace gridscan::sim {

struct BoardSessionSpec {
  // Grey rather than black squares, as a board for structured light is printed: the fringes must
  // keep their modulation on the dark squares too, or a corner has half a neighbourhood of phase.
  Checkerboard board{11, 9, 10, 0.3, 0.85};
  double margin_mm = 10;
  int poses = 12;
  double distance_mm = 400;  // the middle of the depth range the poses cover (+-15 %)
};

// Both orientations with the projector's gamma (RigSpec's 2.2) pre-compensated, as a calibration
// capture is taken once the gamma is known (pipeline/decode/projector_gamma.h).
PatternSequence boardSessionSequence();

// board_to_camera of each pose: tilts of 15..40 degrees about axes spread round the circle, a
// roll of up to 10 degrees, distances across the depth range and small sideways shifts;
// deterministic. Throws gridscan::Error unless 1 <= poses <= 1000.
std::vector<Pose> boardSessionPoses(const BoardSessionSpec& spec);

// The board at the world origin (object "board"), one view per pose.
Scene boardSessionScene(const BoardSessionSpec& spec);

// The (cols-1) x (rows-1) inner corners in the board frame (z = 0), row by row, x fastest.
std::vector<Eigen::Vector3d> boardCorners(const Checkerboard& board);

struct BoardViewTruth {
  Pose board_to_camera;
  std::vector<Eigen::Vector2d> camera;     // per inner corner, boardCorners' order
  std::vector<Eigen::Vector2d> projector;  // the same corners in projector pixels
};

struct BoardViewRender {
  FrameSet frames;
  FrameImage white;  // the projector at full white
  BoardViewTruth truth;
};

// View `view` of a scene holding a checkerboard (the first object with one), as a board capture
// takes it. Construction casts the view once; render() is then cheap for any seed.
//
// The white frame integrates the light over each pixel (3 x 3 rays, as a real pixel's area does),
// where the fringe frames take one ray a pixel: the board's sharp printed edges would otherwise
// alias into a staircase that biases the corners by tenths of a pixel, which no real camera
// shows; the fringes vary slowly and need no such care. Its sensor noise follows
// docs/simulator.md's model on the integrated signal.
class BoardViewRenderer {
 public:
  // Throws gridscan::Error when the scene has no checkerboard or the view is out of range.
  BoardViewRenderer(const RigSpec& rig, const Scene& scene, int view);
  ~BoardViewRenderer();
  BoardViewRenderer(BoardViewRenderer&&) noexcept;
  BoardViewRenderer& operator=(BoardViewRenderer&&) noexcept;

  // The frames use noise seeds seed + k as renderFrameSet does, the white frame one of its own.
  // Throws gridscan::Error when the sequence lacks an orientation.
  BoardViewRender render(const PatternSequence& sequence, std::uint64_t seed) const;
  const BoardViewTruth& truth() const;

  struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace gridscan::sim

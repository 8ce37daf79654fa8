#include "calib/board_observation.h"

#include <variant>

#include "calib/board_detection.h"
#include "pipeline/core/error.h"
#include "pipeline/decode/fringe_decoder.h"

namespace gridscan::calib {
namespace {

// The decoder needs a rig, but only its coordinates are read here (require_depth off), so any
// valid rig of the right resolutions serves.
RigModel nominalRig(int width, int height, const PatternSequence& sequence) {
  CameraIntrinsics camera{
      width, height, double(width), double(width), (width - 1) / 2.0, (height - 1) / 2.0, {}};
  const int pw = sequence.spec().width, ph = sequence.spec().height;
  CameraIntrinsics projector{pw, ph, double(pw), double(pw), (pw - 1) / 2.0, (ph - 1) / 2.0, {}};
  RigModel rig;
  rig.camera = CameraModel::shared(camera);
  rig.projector.intrinsics = projector;
  rig.camera_to_projector.translation = {-100, 0, 0};
  return rig;
}

}  // namespace

BoardObservation observeBoard(const std::string& name, const FrameSet& frames,
                              const FrameImage& white, const BoardGeometry& board,
                              const ProjectorCornerOptions& options) {
  frames.validate(name);
  if (frames.sequence.spec().orientation != FringeOrientation::kBoth)
    throw Error(name + ": pattern sequence \"" + frames.sequence.text() +
                "\" has one fringe orientation; a board view needs both (orient=vh)");
  const auto [ww, wh] =
      std::visit([](const auto& image) { return std::pair(image.width(), image.height()); }, white);
  if (ww != frames.width() || wh != frames.height())
    throw Error(name + ": the white frame is " + std::to_string(ww) + "x" + std::to_string(wh) +
                ", the fringe frames are " + std::to_string(frames.width()) + "x" +
                std::to_string(frames.height()));
  BoardObservation out;
  out.name = name;
  const BoardDetection detection = detectBoard(white, frames.bit_depth, board);
  if (!detection.found) {
    out.problem = detection.problem;
    return out;
  }
  out.found = true;
  DecodeOptions decode_options;
  decode_options.require_depth = false;
  decode_options.threads = 0;
  const FringeDecoder decoder(nominalRig(frames.width(), frames.height(), frames.sequence),
                              frames.sequence, decode_options);
  DecodeMaps maps;
  decoder.decode(frames, &maps);
  const std::vector<ProjectorCorner> fits =
      projectorCorners(maps.projector_u, maps.projector_v, detection.corners, options);
  const std::vector<Eigen::Vector3d> object = boardObjectPoints(board);
  for (std::size_t i = 0; i < fits.size(); ++i) {
    if (!fits[i].valid) {
      out.rejected.push_back("corner " + std::to_string(i) + " (row " +
                             std::to_string(int(i) / board.corners_x) + ", column " +
                             std::to_string(int(i) % board.corners_x) + "): " + fits[i].rejected);
      continue;
    }
    out.corner.push_back(int(i));
    out.object.push_back(object[i]);
    out.camera.push_back(detection.corners[i]);
    out.projector.push_back(fits[i].projector);
  }
  return out;
}

}  // namespace gridscan::calib

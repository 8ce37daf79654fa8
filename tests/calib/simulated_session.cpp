#include "simulated_session.h"

#include <random>
#include <string>

#include "calib/board_detection.h"

namespace gridscan::calib::test {

BoardGeometry sessionBoard(const sim::BoardSessionSpec& spec) {
  return {spec.board.cols - 1, spec.board.rows - 1, spec.board.square_mm};
}

SimulatedSession::SimulatedSession(const sim::RigSpec& r, int poses) : rig(r) {
  sim::BoardSessionSpec spec;
  spec.poses = poses;
  const sim::Scene scene = sim::boardSessionScene(spec);
  for (int view = 0; view < poses; ++view) {
    renderers.emplace_back(rig, scene, view);
    truth.push_back(renderers.back().truth());
  }
}

std::vector<BoardObservation> SimulatedSession::observe(std::uint64_t seed) const {
  std::vector<BoardObservation> out;
  for (std::size_t view = 0; view < renderers.size(); ++view) {
    const sim::BoardViewRender render =
        renderers[view].render(sim::boardSessionSequence(), seed * 100003 + view * 1000);
    out.push_back(
        observeBoard("view_" + std::to_string(view), render.frames, render.white, sessionBoard()));
  }
  return out;
}

std::vector<BoardObservation> syntheticViews(const RigModel& rig, int poses, double camera_sigma_px,
                                             double projector_sigma_px, std::uint64_t seed) {
  sim::BoardSessionSpec spec;
  spec.poses = poses;
  const BoardGeometry board = sessionBoard(spec);
  const std::vector<Eigen::Vector3d> object = boardObjectPoints(board);
  // The session's board is centred on its frame's origin; calib's starts at the first corner.
  const Eigen::Vector3d centre((board.corners_x - 1) * board.square_mm / 2,
                               (board.corners_y - 1) * board.square_mm / 2, 0);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<BoardObservation> out;
  const std::vector<Pose> poses_list = sim::boardSessionPoses(spec);
  for (int v = 0; v < poses; ++v) {
    BoardObservation o;
    o.name = "view_" + std::to_string(v);
    o.found = true;
    const Pose& pose = poses_list[std::size_t(v)];
    const Eigen::Vector3d normal_c = pose.rotation.col(2);
    for (std::size_t i = 0; i < object.size(); ++i) {
      const Eigen::Vector3d x = pose * (object[i] - centre);
      const Eigen::Vector2d camera =
          rig.camera->project(x) + camera_sigma_px * Eigen::Vector2d(normal(rng), normal(rng));
      // The board point the noisy camera pixel sees, as the phase fit reads it.
      const Eigen::Vector2d n = rig.camera->intrinsics().normalizedFromPixel(camera);
      const Eigen::Vector3d ray(n.x(), n.y(), 1);
      const Eigen::Vector3d seen = ray * (normal_c.dot(pose.translation) / normal_c.dot(ray));
      const Eigen::Vector2d projector =
          rig.projector.project(rig.camera_to_projector * seen) +
          projector_sigma_px * Eigen::Vector2d(normal(rng), normal(rng));
      o.corner.push_back(int(i));
      o.object.push_back(object[i]);
      o.camera.push_back(camera);
      o.projector.push_back(projector);
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace gridscan::calib::test

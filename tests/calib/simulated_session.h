// Board sessions for the calibration tests: rendered by the simulator and observed by calib/
// with their truth, or made directly from the truth with Gaussian noise where a test is about the
// solver's bookkeeping rather than the images.
#pragma once

#include <cstdint>
#include <vector>

#include "calib/board_observation.h"
#include "pipeline/core/rig_model.h"
#include "sim/board_session.h"
#include "sim/rig_spec.h"

namespace gridscan::calib::test {

// The board of sim::BoardSessionSpec, as calib/ counts it.
BoardGeometry sessionBoard(const sim::BoardSessionSpec& spec = {});

struct SimulatedSession {
  sim::RigSpec rig;
  std::vector<sim::BoardViewRenderer> renderers;
  std::vector<sim::BoardViewTruth> truth;

  // `poses` views of sim::boardSessionScene, each cast once.
  SimulatedSession(const sim::RigSpec& rig, int poses);
  // Every view rendered with noise from `seed` and observed.
  std::vector<BoardObservation> observe(std::uint64_t seed) const;
};

// The session's corners projected through `rig` without images, each view's camera pixels with
// noise `camera_sigma_px` and projector pixels read at the noisy camera pixel with noise
// `projector_sigma_px` (as the phase fit reads them), every view's board pose from
// sim::boardSessionPoses.
std::vector<BoardObservation> syntheticViews(const RigModel& rig, int poses, double camera_sigma_px,
                                             double projector_sigma_px, std::uint64_t seed);

}  // namespace gridscan::calib::test

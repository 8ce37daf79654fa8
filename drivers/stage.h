// Stage: what turns the subject between the views of a scan, today a turntable. Small on purpose:
// move to an angle, say where it is, and (where the stage knows its place in the rig) guess the
// camera's pose at that angle, which a patch carries until alignment refines it.
//
// Ownership as for Camera: the factory returns a std::unique_ptr; driven from one thread at a time.
// Errors are gridscan::Error whose message starts with id().
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "pipeline/core/pose.h"

namespace gridscan::drivers {

class Stage {
 public:
  virtual ~Stage() = default;
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;

  // The URI it was made from: names it in errors and logs.
  const std::string& id() const { return id_; }

  // Turns to `degrees` (finite; taken modulo 360) and returns once there. Throws naming the stage
  // for an angle it cannot reach.
  void moveTo(double degrees);
  // The angle it stands at, in [0, 360).
  double position() const { return position_; }
  // camera_to_world of the rig's camera at the current position, if the stage knows it.
  virtual std::optional<Pose> poseGuess() const = 0;

 protected:
  explicit Stage(std::string id) : id_(std::move(id)) {}

 private:
  // `degrees` in [0, 360).
  virtual void doMoveTo(double degrees) = 0;

  std::string id_;
  double position_ = 0;
};

}  // namespace gridscan::drivers

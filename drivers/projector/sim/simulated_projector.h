// The simulated projector: a Projector that drives a SimScreen, either the in-process SimRigState
// (borrowed) or the control link of a gridscan-simcam process (owned). Besides the Projector
// interface it stands for the turntable: setView() says which view of the scene faces the rig.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "drivers/device_context.h"
#include "drivers/projector.h"
#include "drivers/sim/sim_screen.h"

namespace gridscan::drivers {

class SimulatedProjector final : public Projector {
 public:
  // Drives `screen`, borrowed: it must outlive the projector.
  SimulatedProjector(std::string id, SimScreen& screen);
  // Drives a screen it owns.
  SimulatedProjector(std::string id, std::unique_ptr<SimScreen> screen);
  ~SimulatedProjector() override;

  const std::string& id() const override { return id_; }
  void load(const PatternSequence& sequence) override;
  int patternCount() const override { return pattern_count_; }
  void start() override;
  void stop() override;
  bool started() const override { return started_; }
  void show(int pattern_index) override;
  std::optional<int> showing() const override { return showing_; }

  // Turns the turntable to `view`; what is shown stays shown, now on that view. Throws
  // gridscan::Error for a view the scene does not have.
  void setView(int view);
  int view() const { return view_; }

 private:
  void publish(std::optional<int> pattern);

  std::string id_;
  std::unique_ptr<SimScreen> owned_screen_;
  SimScreen& screen_;
  int pattern_count_ = 0;
  bool started_ = false;
  std::optional<int> showing_;
  int view_ = 0;
};

// The factory's "sim": a SimulatedProjector on context.sim_rig (gridscan::Error when there is none,
// or given an argument).
std::unique_ptr<Projector> makeSimulatedProjector(std::string_view argument,
                                                  const DeviceContext& context);
// The factory's "simcam:<address>[:<port>]": a SimulatedProjector driving the gridscan-simcam
// process there through a SimcamLink (port: simcam::kDefaultControlPort).
std::unique_ptr<Projector> makeSimcamProjector(std::string_view argument,
                                               const DeviceContext& context);

}  // namespace gridscan::drivers

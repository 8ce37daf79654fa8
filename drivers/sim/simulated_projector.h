// The simulated projector: a Projector that lights a sim::PatternScreen, either an in-process
// VirtualRig (borrowed) or the RemoteScreen of a gridscan-simcam process (owned). Besides the
// Projector interface it stands for the turntable: setView() says which view of the scene faces
// the rig. It offers both modes: the host steps it (show), or it runs a sequence (run) on the
// screen's clock, the in-process rig's thread or the gridscan-simcam process's, which pulses the
// camera's trigger line at each pattern.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "drivers/projector.h"
#include "sim/virtual_rig/pattern_screen.h"

namespace gridscan::drivers {

class SimulatedProjector final : public Projector {
 public:
  // Lights `screen`, borrowed: it must outlive the projector.
  SimulatedProjector(std::string id, sim::PatternScreen& screen);
  // Lights a screen it owns.
  SimulatedProjector(std::string id, std::unique_ptr<sim::PatternScreen> screen);
  ~SimulatedProjector() override;

  // Turns the turntable to `view`; what is shown stays shown, now on that view. Throws
  // gridscan::Error for a view the scene does not have. During a run it aborts the run (dark).
  void setView(int view);
  int view() const { return view_; }

 private:
  void doLoad(const PatternSequence& sequence) override;
  void doStart() override;
  void doStop() override;
  void doShow(int pattern_index) override;
  void doRun(const RunTiming& timing) override;

  void publish(std::optional<int> pattern, int view);

  std::unique_ptr<sim::PatternScreen> owned_screen_;
  sim::PatternScreen& screen_;
  int view_ = 0;
};

}  // namespace gridscan::drivers

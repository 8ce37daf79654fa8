#include "drivers/projector/sim/simulated_projector.h"

#include <charconv>
#include <utility>

#include "drivers/projector/sim/simcam_link.h"
#include "drivers/sim/sim_rig_state.h"
#include "pipeline/core/error.h"

namespace gridscan::drivers {

SimulatedProjector::SimulatedProjector(std::string id, SimScreen& screen)
    : id_(std::move(id)), screen_(screen) {}

SimulatedProjector::SimulatedProjector(std::string id, std::unique_ptr<SimScreen> screen)
    : id_(std::move(id)), owned_screen_(std::move(screen)), screen_(*owned_screen_) {}

SimulatedProjector::~SimulatedProjector() {
  // Going dark may fail (the simcam process is gone); a destructor has no one to tell.
  try {
    stop();
  } catch (const Error&) {
  }
}

void SimulatedProjector::load(const PatternSequence& sequence) {
  if (started_) throw Error(id_ + ": load while started (stop first)");
  try {
    screen_.load(sequence);
  } catch (const Error& e) {
    throw Error(id_ + ": " + e.what());
  }
  pattern_count_ = sequence.count();
}

void SimulatedProjector::start() {
  if (started_) return;
  if (pattern_count_ == 0) throw Error(id_ + ": start before a pattern sequence was loaded");
  publish(std::nullopt);
  started_ = true;
}

void SimulatedProjector::stop() {
  if (!started_) return;
  started_ = false;
  publish(std::nullopt);
}

void SimulatedProjector::show(int pattern_index) {
  if (!started_) throw Error(id_ + ": show while stopped");
  if (pattern_index < 0 || pattern_index >= pattern_count_)
    throw Error(id_ + ": pattern " + std::to_string(pattern_index) + " is outside 0.." +
                std::to_string(pattern_count_ - 1) + " of the loaded sequence");
  publish(pattern_index);
}

void SimulatedProjector::setView(int view) {
  const int previous = view_;
  view_ = view;
  try {
    publish(showing_);
  } catch (const Error&) {
    view_ = previous;
    throw;
  }
}

void SimulatedProjector::publish(std::optional<int> pattern) {
  try {
    screen_.show(pattern, view_);
  } catch (const Error& e) {
    throw Error(id_ + ": " + e.what());
  }
  showing_ = pattern;
}

std::unique_ptr<Projector> makeSimulatedProjector(std::string_view argument,
                                                  const DeviceContext& context) {
  if (!argument.empty())
    throw Error(
        "projector 'sim:" + std::string(argument) +
        "': the simulated projector takes no argument (for a simcam process: simcam:<address>)");
  if (!context.sim_rig)
    throw Error("projector 'sim': no simulated rig to light (DeviceContext::sim_rig is not set)");
  return std::make_unique<SimulatedProjector>("sim", *context.sim_rig);
}

std::unique_ptr<Projector> makeSimcamProjector(std::string_view argument, const DeviceContext&) {
  const std::string uri = "simcam:" + std::string(argument);
  const std::size_t colon = argument.find(':');
  const std::string address(argument.substr(0, colon));
  int port = simcam::kDefaultControlPort;
  if (colon != std::string_view::npos) {
    const std::string_view digits = argument.substr(colon + 1);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), port);
    if (ec != std::errc() || end != digits.data() + digits.size())
      throw Error("projector '" + uri + "': '" + std::string(digits) + "' is not a port number");
  }
  if (address.empty()) throw Error("projector '" + uri + "': needs the simcam's address");
  try {
    return std::make_unique<SimulatedProjector>(uri, std::make_unique<SimcamLink>(address, port));
  } catch (const Error& e) {
    throw Error("projector '" + uri + "': " + e.what());
  }
}

}  // namespace gridscan::drivers

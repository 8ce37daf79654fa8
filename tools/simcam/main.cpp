// gridscan-simcam: a GigE Vision camera on a local address that serves the simulated rig's images,
// built on Aravis's fake GigE Vision camera. docs/simcam.md tells how to run and drive it.
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "sim/rig_spec.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/virtual_rig/control_protocol.h"
#include "sim/virtual_rig/control_server.h"
#include "sim/virtual_rig/virtual_rig.h"
#include "tools/simcam/interface_address.h"
#include "tools/simcam/simcam_device.h"

namespace gridscan::simcam {
namespace {

struct Options {
  std::string interface = "127.0.0.1";
  std::string serial = "SIM01";
  int control_port = sim::control::kDefaultPort;
  std::string scene = "sphere-on-plane";
  std::string sensor;
  std::string sequence = PatternSequence().text();
  double trigger_rate_hz = 1000;
  double gvsp_lost_ratio = 0;
  std::vector<std::uint64_t> drop_pulses;
  bool verbose = false;
};

int run(const Options& o, const sigset_t& signals) {
  const std::string address = interfaceAddress(o.interface);
  sim::RigSpec spec;
  try {
    spec = sim::withSensor(spec, o.sensor);
  } catch (const Error& e) {
    throw Error(std::string("--sensor: ") + e.what());
  }
  sim::VirtualRig rig(spec, sim::namedScene(o.scene));
  rig.load(PatternSequence::parse(o.sequence));
  // Every view is cast before serving, so that neither the first frame nor a turn of the stage
  // waits for a cast: a show on a new view replies only once the view is cast, and a projector
  // waits for the reply (3 tries of 300 ms), which a 1280x1024 cast on a busy machine outlasts.
  for (int view = 0; view < rig.imager().viewCount(); ++view) rig.imager().prepare(view);
  rig.dropPulses({o.drop_pulses.begin(), o.drop_pulses.end()});
  SimcamDevice device({address, o.serial, o.trigger_rate_hz, o.gvsp_lost_ratio}, rig);
  // The fake camera looks for a trigger once per 1/rate: two pulses within one look would merge.
  rig.setShortestRunPeriod(
      std::chrono::microseconds(std::int64_t(std::ceil(2e6 / o.trigger_rate_hz))));
  sim::ControlServer control(address, o.control_port, rig, o.verbose,
                             [&device] { device.flushWire(); });

  const int signal_fd = signalfd(-1, &signals, SFD_CLOEXEC);
  if (signal_fd < 0) throw Error(std::string("cannot watch signals: ") + std::strerror(errno));
  std::fprintf(stderr,
               "gridscan-simcam: serving %s on %s (GVCP %d, control %d): %dx%d sensor, scene "
               "'%s' with %d views, sequence %s\n",
               device.deviceId().c_str(), address.c_str(), SimcamDevice::kGvcpPort, o.control_port,
               rig.imager().width(), rig.imager().height(), o.scene.c_str(),
               rig.imager().viewCount(), rig.showing().sequence->text().c_str());

  pollfd fds[2] = {{control.fd(), POLLIN, 0}, {signal_fd, POLLIN, 0}};
  for (;;) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      throw Error(std::string("poll: ") + std::strerror(errno));
    }
    if (fds[1].revents & POLLIN) {
      signalfd_siginfo info{};
      const ssize_t got = read(signal_fd, &info, sizeof info);
      std::fprintf(stderr, "gridscan-simcam: %s, stopping after %llu frames\n",
                   got == ssize_t(sizeof info) ? strsignal(int(info.ssi_signo)) : "signal",
                   static_cast<unsigned long long>(device.framesServed()));
      close(signal_fd);
      return 0;
    }
    if (fds[0].revents & POLLIN) control.handleOne();
  }
}

}  // namespace
}  // namespace gridscan::simcam

int main(int argc, char** argv) {
  // Before any thread exists (Aravis starts its own), so SIGINT and SIGTERM reach only the
  // signalfd and the process shuts down through its destructors.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  gridscan::simcam::Options o;
  CLI::App app{
      "gridscan-simcam: a GigE Vision camera on a local address that serves the "
      "simulated rig's images (docs/simcam.md)"};
  app.add_option("-i,--interface", o.interface, "IPv4 address or interface name to serve on")
      ->capture_default_str();
  app.add_option("-s,--serial", o.serial,
                 "serial number; Aravis lists the device as gridscan-simcam-<serial>")
      ->capture_default_str();
  app.add_option("--control-port", o.control_port,
                 "UDP port, on the same address, where a projector says which pattern and view "
                 "are current")
      ->capture_default_str();
  app.add_option("--scene", o.scene, "the scene, as sim::namedScene takes it (e.g. part:views=8)")
      ->capture_default_str();
  app.add_option(
      "--sensor", o.sensor,
      "sensor WIDTHxHEIGHT behind the default rig's lens (default: the rig's 1280x1024)");
  app.add_option("--sequence", o.sequence,
                 "pattern sequence shown until a projector loads one (PatternSequence text form)")
      ->capture_default_str();
  app.add_option("--trigger-rate", o.trigger_rate_hz,
                 "how often (Hz) the camera looks for a software trigger")
      ->capture_default_str();
  app.add_option("--gvsp-lost-ratio", o.gvsp_lost_ratio,
                 "share (0 .. 1) of stream packets dropped instead of sent, to test a lossy link; "
                 "dropped packets are not resent")
      ->capture_default_str();
  app.add_option("--drop-pulse", o.drop_pulses,
                 "simulated wire fault: the N-th trigger pulse the projector fires (from 1, over "
                 "the simcam's life) never reaches the camera; repeatable")
      ->check(CLI::PositiveNumber);
  app.add_flag("-v,--verbose", o.verbose, "log every show request");
  CLI11_PARSE(app, argc, argv);

  try {
    return gridscan::simcam::run(o, signals);
  } catch (const gridscan::Error& e) {
    std::fprintf(stderr, "gridscan-simcam: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gridscan-simcam: unexpected failure: %s\n", e.what());
    return 1;
  }
}

// A gridscand for the bench suites, set up as `make demo` sets it up (scripts/demo): the camera is
// a gridscan-simcam on 127.0.0.1 through Aravis, the projector is the simcam's, the simulated stage
// turns the simcam's scene, and the calibration is the simcam's true rig. Control on ipc:// in a
// directory of its own, the stream on loopback TCP.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "clients/client/client.h"
#include "tests/support/child_process.h"

namespace gridscan::bench {

struct DaemonSetup {
  std::string scene = "part:views=8";  // the simcam's scene, whose views the stage turns through
  int width = 1280, height = 1024;     // the simcam's sensor
  int zstd_level = 0;                  // store.zstd_level; 0: the config's default
};

class DaemonProcess {
 public:
  // Writes the rig file and the config into `dir` (created), starts `program` (gridscand) and
  // waits until its control socket is bound; std::runtime_error with its log when it exits first
  // or takes more than 60 s.
  DaemonProcess(const std::string& program, const std::filesystem::path& dir,
                const DaemonSetup& setup);
  // SIGTERM; a daemon that does not exit 0 is named on stderr with its log.
  ~DaemonProcess();
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  client::Client& control() { return *control_; }
  const std::string& controlEndpoint() const { return control_endpoint_; }
  // The bound tcp:// stream endpoint, from status.
  const std::string& streamEndpoint() const { return stream_endpoint_; }
  testing::ChildProcess& process() { return *process_; }

  // Stops it (SIGTERM) and throws std::runtime_error with its log unless it exits 0.
  void stop();

 private:
  std::string control_endpoint_;
  std::string stream_endpoint_;
  std::unique_ptr<testing::ChildProcess> process_;
  std::unique_ptr<client::Client> control_;
  bool stopped_ = false;
};

// A scan of `views` views through the control socket, timed from its request until status says it
// is over (polled every `poll`): what a scan costs end to end with no stream subscriber of ours. A
// scan that failed is a result (`error` says why); one that does not end in time throws.
struct TimedScan {
  std::uint64_t scan_id = 0;
  int stored = 0;
  double seconds = 0;
  std::uint64_t published = 0;  // stream messages the daemon sent during it (status "published")
  std::string error;            // the daemon's last error when the scan failed, else empty
};
TimedScan timedScan(client::Client& control, int views,
                    std::chrono::milliseconds poll = std::chrono::milliseconds(20));

}  // namespace gridscan::bench

// SimcamProcess: a gridscan-simcam the test starts on 127.0.0.1 and always stops.
//
// Two GigE Vision devices cannot share an address (both want its GVCP port 3956), a loopback alias
// such as 127.0.0.2 needs root to add, and ctest runs tests in parallel. So every test that runs a
// device on an address first takes an exclusive lock on /tmp/gridscan-gige-<address>.lock, held
// until its device is gone; GigE tests run one at a time while the others run beside them. With
// the lock held, a GVCP port already taken on the address is a device the test did not start, and
// the lock refuses at once ("another GigE Vision device answers on 127.0.0.1:3956").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tests/support/child_process.h"

namespace gridscan::testing {

class AddressLock {
 public:
  explicit AddressLock(const std::string& address);
  ~AddressLock();
  AddressLock(const AddressLock&) = delete;
  AddressLock& operator=(const AddressLock&) = delete;

 private:
  int fd_ = -1;
};

struct SimcamSetup {
  std::string serial = "TEST01";
  std::string sensor = "160x128";
  std::string scene = "sphere-on-plane:views=3";
  // Looking for triggers at 2 kHz keeps a trigger-to-frame round trip near a millisecond.
  std::string trigger_rate = "2000";
  std::vector<std::string> extra_args;
};

class SimcamProcess {
 public:
  static constexpr const char* kAddress = "127.0.0.1";

  // Starts the simcam and waits until its control port answers; throws std::runtime_error with
  // the simcam's log when it does not come up.
  explicit SimcamProcess(const SimcamSetup& setup = {});

  const SimcamSetup& setup() const { return setup_; }
  std::string deviceId() const { return "gridscan-simcam-" + setup_.serial; }
  ChildProcess& process() { return *process_; }

 private:
  SimcamSetup setup_;
  AddressLock lock_;
  std::unique_ptr<ChildProcess> process_;
};

// Arguments for gridscan-simcam from a setup, and where a test's process logs go.
std::vector<std::string> simcamArguments(const SimcamSetup& setup);
std::string logPath(const std::string& name);

}  // namespace gridscan::testing

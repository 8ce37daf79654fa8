// What the bench suites that stream from a gridscan-simcam share: the simcam on 127.0.0.1, started
// under the address's lock, and the Aravis backend free-running from it (suite `camera` times it
// against arv-camera-test; suite `scan` takes it as the camera-alone rate).
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "drivers/camera.h"
#include "tests/support/child_process.h"

namespace gridscan::bench {

inline constexpr const char* kSimcamAddress = "127.0.0.1";

// Every GigE test and bench on this machine takes this lock before it serves a device on the
// address (tests/support/simcam_process.h): two devices cannot share it.
class AddressLock {
 public:
  AddressLock();
  ~AddressLock();
  AddressLock(const AddressLock&) = delete;
  AddressLock& operator=(const AddressLock&) = delete;

 private:
  int fd_ = -1;
};

// Starts `program` (gridscan-simcam) on kSimcamAddress with `args` added, logging to `log_path`,
// and waits until it says it serves; std::runtime_error with its log when it exits or takes more
// than `timeout_s`.
std::unique_ptr<testing::ChildProcess> startSimcam(const std::string& program,
                                                   const std::vector<std::string>& args,
                                                   const std::string& log_path,
                                                   int timeout_s = 120);

// User plus system time of this process (RUSAGE_SELF) or of its reaped children (RUSAGE_CHILDREN).
double cpuSeconds(int who);
// User plus system time of a running process, from /proc/<pid>/stat.
double processCpuSeconds(pid_t pid);

struct Run {
  double seconds = 0;  // streaming time
  double frames = 0;
  double cpu_s = 0;
  double simcam_cpu_s = 0;
  double broken = 0;  // frames lost, incomplete or timed out
};

Run& operator+=(Run& a, const Run& b);

// Free-running full-sensor Mono8 at `rate_hz`, as either client of suite `camera` then finds the
// device: the backend sets all but the rate itself, arv-camera-test only the rate.
void prepareDevice(const drivers::SensorSize& sensor, double rate_hz);

// The backend (aravis:<kSimcamAddress>) grabbing free-running Mono8 frames for `seconds`, each
// copied out of the stream buffer and nothing else done with it.
Run runBackend(pid_t simcam, int seconds);

}  // namespace gridscan::bench

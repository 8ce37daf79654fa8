// Bench suite `camera`: our Aravis backend streaming 1280x1024 Mono8 frames from a gridscan-simcam
// on loopback, against Aravis's own arv-camera-test-0.8 on the same device in the same run. Both
// free-run: the device sends frames at its own rate, so what is timed is the streaming path alone
// (GVSP packets to a frame, the frame to the caller), not the trigger round trip. Each client runs
// at the simcam's default 25 Hz, which both keep up with, and at 1000 Hz, which asks for as many
// frames as the simcam can render and send.
//
// Frame rate: frames delivered over the streaming time. CPU per frame: the client process's user
// plus system time, from opening the device to closing it, over its frames (getrusage: our own
// process for the backend, the reaped child for arv-camera-test). The simcam's own CPU is read from
// /proc/<pid>/stat around each run. Client and simcam share the machine's cores.
#include <arv.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench/report.h"
#include "drivers/camera.h"
#include "drivers/camera/aravis/glib_handles.h"
#include "drivers/factory.h"
#include "pipeline/core/error.h"
#include "tests/support/child_process.h"

namespace gridscan::bench {
namespace {

using Clock = std::chrono::steady_clock;
using testing::ChildProcess;

constexpr const char* kAddress = "127.0.0.1";
constexpr const char* kPeer = "arv-camera-test-0.8";
constexpr int kSeconds = 8;  // streaming time of one run
constexpr int kRounds = 2;   // runs of each client at each rate, taking turns

// Every GigE test and bench on this machine takes this lock before it serves a device on the
// address (tests/support/simcam_process.h): two devices cannot share it.
class AddressLock {
 public:
  AddressLock() {
    const std::string path = std::string("/tmp/gridscan-gige-") + kAddress + ".lock";
    fd_ = open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0 || flock(fd_, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + path);
  }
  ~AddressLock() { close(fd_); }
  AddressLock(const AddressLock&) = delete;
  AddressLock& operator=(const AddressLock&) = delete;

 private:
  int fd_ = -1;
};

double cpuSeconds(int who) {
  rusage usage{};
  getrusage(who, &usage);
  auto seconds = [](const timeval& t) { return double(t.tv_sec) + double(t.tv_usec) * 1e-6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// User plus system time of a running process, from /proc/<pid>/stat (fields 14 and 15).
double processCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // after "pid (comm) "
  std::string field;
  double ticks = 0;
  for (int i = 3; fields >> field && i <= 15; ++i)
    if (i >= 14) ticks += std::stod(field);
  return ticks / double(sysconf(_SC_CLK_TCK));
}

struct Run {
  double seconds = 0;  // streaming time
  double frames = 0;
  double cpu_s = 0;
  double simcam_cpu_s = 0;
  double broken = 0;  // frames lost, incomplete or timed out
};

Run& operator+=(Run& a, const Run& b) {
  a.seconds += b.seconds, a.frames += b.frames, a.cpu_s += b.cpu_s;
  a.simcam_cpu_s += b.simcam_cpu_s, a.broken += b.broken;
  return a;
}

// Free-running full-sensor Mono8 at `rate_hz`, as either client then finds the device: the backend
// sets all but the rate itself, arv-camera-test only the rate.
void prepareDevice(const drivers::SensorSize& sensor, double rate_hz) {
  drivers::GErrorSink err;
  drivers::GObjectPtr<ArvCamera> camera(arv_camera_new(kAddress, err.out()));
  err.check(kAddress, "opening");
  arv_camera_clear_triggers(camera.get(), err.out());
  err.check(kAddress, "clearing triggers");
  arv_camera_set_pixel_format_from_string(camera.get(), "Mono8", err.out());
  err.check(kAddress, "setting Mono8");
  arv_camera_set_region(camera.get(), 0, 0, sensor.width, sensor.height, err.out());
  err.check(kAddress, "setting the region");
  arv_camera_set_frame_rate(camera.get(), rate_hz, err.out());
  err.check(kAddress, "setting the frame rate");
}

Run runBackend(pid_t simcam) {
  Run run;
  const double cpu0 = cpuSeconds(RUSAGE_SELF), simcam0 = processCpuSeconds(simcam);
  {
    const auto camera = drivers::makeCamera(std::string("aravis:") + kAddress);
    drivers::CameraConfig config = camera->config();
    config.trigger_mode = drivers::TriggerMode::FreeRun;
    config.pixel_format = PixelFormat::Mono8;
    camera->configure(config);
    camera->start();
    const auto start = Clock::now(), end = start + std::chrono::seconds(kSeconds);
    while (Clock::now() < end) {
      try {
        if (camera->grab(std::chrono::milliseconds(1000)))
          ++run.frames;
        else
          ++run.broken;
      } catch (const Error&) {
        ++run.broken;  // a broken frame; the camera stays started
      }
    }
    run.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    camera->stop();
    run.broken += double(camera->stats().lost);
  }
  run.cpu_s = cpuSeconds(RUSAGE_SELF) - cpu0;
  run.simcam_cpu_s = processCpuSeconds(simcam) - simcam0;
  return run;
}

// A counter of arv-camera-test's closing summary ("n_completed_buffers    = 188").
double counter(const std::string& output, const std::string& name) {
  const std::size_t at = output.find(name + " ");
  const std::size_t equals = at == std::string::npos ? at : output.find('=', at);
  if (equals == std::string::npos)
    throw std::runtime_error(std::string(kPeer) + " printed no " + name + ":\n" + output);
  return std::atof(output.c_str() + equals + 1);
}

Run runPeer(const std::string& program, double rate_hz, pid_t simcam, const std::string& log_path) {
  Run run;
  const double cpu0 = cpuSeconds(RUSAGE_CHILDREN), simcam0 = processCpuSeconds(simcam);
  ChildProcess peer(program,
                    {"--name", kAddress, "--frequency", std::to_string(rate_hz), "--duration",
                     std::to_string(kSeconds)},
                    log_path);
  const auto status = peer.wait(std::chrono::seconds(kSeconds + 60));
  if (status.value_or(-1) != 0)
    throw std::runtime_error(std::string(kPeer) + " failed or hung:\n" + peer.output());
  // Reaped by now, and the only child reaped in between, so the difference is its time alone.
  run.cpu_s = cpuSeconds(RUSAGE_CHILDREN) - cpu0;
  run.simcam_cpu_s = processCpuSeconds(simcam) - simcam0;
  const std::string output = peer.output();
  run.seconds = kSeconds;
  run.frames = counter(output, "n_completed_buffers");
  run.broken = counter(output, "n_failures") + counter(output, "n_missing_frames") +
               counter(output, "n_timeouts");
  return run;
}

void waitUntilServing(ChildProcess& simcam) {
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (simcam.output().find("gridscan-simcam: serving") == std::string::npos) {
    if (!simcam.running() || Clock::now() > deadline)
      throw std::runtime_error("gridscan-simcam did not come up:\n" + simcam.output());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

int run(const char* out_path) {
  const std::string simcam_program = GRIDSCAN_BENCH_SIMCAM;
  const std::string peer_program = GRIDSCAN_BENCH_ARV_CAMERA_TEST;
  if (peer_program.empty())
    throw std::runtime_error(std::string(kPeer) +
                             " was not found when configuring (Debian package aravis-tools)");
  const std::filesystem::path logs = std::filesystem::path(out_path).parent_path() / "camera-logs";
  std::filesystem::create_directories(logs);

  const AddressLock lock;
  ChildProcess simcam(simcam_program, {"--interface", kAddress, "--serial", "BENCH"},
                      (logs / "simcam.log").string());
  waitUntilServing(simcam);
  const drivers::SensorSize sensor{1280, 1024};  // the simcam's default rig

  Report report("camera");
  for (const double rate_hz : {25.0, 1000.0}) {
    Run ours, peer;
    for (int round = 0; round < kRounds; ++round) {
      prepareDevice(sensor, rate_hz);
      ours += runBackend(simcam.pid());
      prepareDevice(sensor, rate_hz);
      peer += runPeer(peer_program, rate_hz, simcam.pid(),
                      (logs / ("arv-camera-test-" + std::to_string(int(rate_hz)) + "-" +
                               std::to_string(round) + ".log"))
                          .string());
    }
    // Every row is aravis:127.0.0.1, a gridscan-simcam's 1280x1024 Mono8.
    const std::string name = "free-run " + std::to_string(int(rate_hz)) + " Hz: ";
    char simcam_note[256];
    std::snprintf(simcam_note, sizeof simcam_note,
                  "the simcam used %.0f%% of a core beside gridscan, %.0f%% beside the peer; "
                  "client and simcam share %u cores",
                  100 * ours.simcam_cpu_s / ours.seconds, 100 * peer.simcam_cpu_s / peer.seconds,
                  std::thread::hardware_concurrency());
    char broken_note[128];
    std::snprintf(broken_note, sizeof broken_note,
                  "; frames lost, broken or timed out: gridscan %.0f, peer %.0f", ours.broken,
                  peer.broken);
    report.add({name + "frame rate", ours.frames / ours.seconds, "frames/s", kPeer,
                peer.frames / peer.seconds,
                std::string("higher is better, so a ratio below 1 favours gridscan; ") +
                    simcam_note + broken_note});
    report.add({name + "client CPU per frame", 1e3 * ours.cpu_s / ours.frames, "ms", kPeer,
                1e3 * peer.cpu_s / peer.frames,
                "process user+system time from open to close over frames; gridscan copies each "
                "frame out of the stream buffer, the peer does not"});
    report.add({name + "simcam CPU per frame", 1e3 * ours.simcam_cpu_s / ours.frames, "ms",
                "simcam serving the peer", 1e3 * peer.simcam_cpu_s / peer.frames,
                "rendering and sending one frame; the cost behind the frame rate"});
  }
  report.write(out_path);
  return 0;
}

}  // namespace
}  // namespace gridscan::bench

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bench_camera OUT.json\n");
    return 2;
  }
  try {
    return gridscan::bench::run(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_camera: %s\n", e.what());
    return 1;
  }
}

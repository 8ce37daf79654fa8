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
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench/camera/simcam_stream.h"
#include "bench/report.h"
#include "tests/support/child_process.h"

namespace gridscan::bench {
namespace {

using testing::ChildProcess;

constexpr const char* kAddress = kSimcamAddress;
constexpr const char* kPeer = "arv-camera-test-0.8";
constexpr int kSeconds = 8;  // streaming time of one run
constexpr int kRounds = 2;   // runs of each client at each rate, taking turns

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

int run(const char* out_path) {
  const std::string simcam_program = GRIDSCAN_BENCH_SIMCAM;
  const std::string peer_program = GRIDSCAN_BENCH_ARV_CAMERA_TEST;
  if (peer_program.empty())
    throw std::runtime_error(std::string(kPeer) +
                             " was not found when configuring (Debian package aravis-tools)");
  const std::filesystem::path logs = std::filesystem::path(out_path).parent_path() / "camera-logs";
  std::filesystem::create_directories(logs);

  const AddressLock lock;
  const auto simcam =
      startSimcam(simcam_program, {"--serial", "BENCH"}, (logs / "simcam.log").string());
  const drivers::SensorSize sensor{1280, 1024};  // the simcam's default rig

  Report report("camera");
  for (const double rate_hz : {25.0, 1000.0}) {
    Run ours, peer;
    for (int round = 0; round < kRounds; ++round) {
      prepareDevice(sensor, rate_hz);
      ours += runBackend(simcam->pid(), kSeconds);
      prepareDevice(sensor, rate_hz);
      peer += runPeer(peer_program, rate_hz, simcam->pid(),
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
  return gridscan::bench::suiteMain(argc, argv, "bench_camera", gridscan::bench::run);
}

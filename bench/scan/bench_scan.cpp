// Bench suite `scan` (issue 16): views per second end to end, gridscand scanning a
// gridscan-simcam at 1280x1024 with 12 patterns a view (as `make demo` runs them), against the rate
// the camera alone sustains from the same simcam in the same run: the Aravis backend free-running
// with no decode (suite `camera`'s client, bench/camera/simcam_stream.h), its frames per second
// over the 12 patterns of a view. They take turns, three times: the camera alone, then a daemon
// started for one scan of 12 views and stopped (a GigE Vision camera has one controller at a
// time) at each store.zstd_level measured, the default first. A scan is timed from its request
// until its scan_done event; each view_done brings the daemon's own capture, decode and store
// times. Then, with no daemon, the acquisition library captures
// views from the same devices (the Aravis camera, the simcam's projector) in one CaptureSession,
// as gridscand does a scan, and its FrameRecords split a pattern's time: show, trigger, until the
// exposure (the simcam stamps a software-triggered frame with the host's CLOCK_REALTIME when it
// starts rendering it), until the frame reached the host, until grab() returned it; what a view
// costs beyond its patterns; and the session's start, once a scan.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "bench/camera/simcam_stream.h"
#include "bench/daemon/daemon_process.h"
#include "bench/report.h"
#include "clients/client/client.h"
#include "daemon/acquisition/sequence_capture.h"
#include "drivers/factory.h"

namespace gridscan::bench {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kRounds = 3;
constexpr int kViews = 12;
constexpr int kCameraSeconds = 8;
constexpr double kGoal = 0.9;  // of the camera-alone rate
// The store's zstd levels scanned each round: the default config's, which the goal is measured
// at, then 3 (pipeline/io's default, the store's level before store.zstd_level).
constexpr int kLevels[] = {1, 3};
const drivers::SensorSize kSensor{1280, 1024};

struct Scan {
  double seconds = 0;
  int stored = 0;
  std::string error;  // the daemon's error events, when a view or the scan failed
  int patterns = 0;   // frames a view, from the daemon's devices
  std::vector<double> capture_ms, decode_ms, store_ms;
  double patch_bytes = 0;  // the store's bytes over its patches after the scan
};

// One scan of kViews views, followed on the stream's events (no patches).
Scan scanOnce(DaemonProcess& daemon) {
  Scan scan;
  scan.patterns = daemon.control().devices()["patterns"];
  client::Subscriber events(daemon.streamEndpoint(), /*patches=*/false);
  // The subscription travels to the daemon after connect (ZeroMQ's slow joiner); scan_started is
  // the first event it sends, so missing it would show.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const auto start = Clock::now();
  const std::uint64_t id = daemon.control().scan(kViews);
  bool started = false;
  for (;;) {
    const auto message = events.next(std::chrono::seconds(60));
    if (!message)
      throw std::runtime_error("gridscand sent no event for 60 s during scan " +
                               std::to_string(id) + ":\n" + daemon.process().output());
    const nlohmann::json& event = std::get<nlohmann::json>(*message);
    const std::string kind = event.value("event", "");
    if (kind == "scan_started") started = true;
    if (kind == "view_done") {
      scan.capture_ms.push_back(event["capture_ms"]);
      scan.decode_ms.push_back(event["decode_ms"]);
      scan.store_ms.push_back(event["store_ms"]);
    }
    if (kind == "error") scan.error += (scan.error.empty() ? "" : "; ") + event.dump();
    if (kind == "scan_done" && event["scan_id"] == id) {
      scan.seconds = std::chrono::duration<double>(Clock::now() - start).count();
      scan.stored = event["stored"];
      const nlohmann::json store = daemon.control().status()["store"];
      scan.patch_bytes = store["bytes"].get<double>() / store["patches"].get<double>();
      if (!started || scan.capture_ms.size() != std::size_t(scan.stored))
        throw std::runtime_error("scan " + std::to_string(id) + ": the events subscriber missed " +
                                 "events (scan_started seen: " + (started ? "yes" : "no") + ", " +
                                 std::to_string(scan.capture_ms.size()) + " view_done for " +
                                 std::to_string(scan.stored) + " stored)");
      return scan;
    }
  }
}

double mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return sum / double(v.size());
}

// Per pattern, ms: show() from the previous pattern's grab (the simcam's control port), trigger()
// (GVCP), from the trigger to the exposure (the simcam's look for a trigger), from the exposure to
// the frame's arrival (render, then the send's first packet), from arrival to grab() returning it
// (the rest of the transfer, the stream's delivery and the copy). Pattern 0 apart (views 1 on,
// after the previous view; it has no previous grab), and the first view's pattern 0 apart again,
// since it follows the devices' start.
struct Steps {
  std::vector<double> show, trigger, to_exposure, to_arrival, to_grabbed;
};

struct PatternTiming {
  Steps first, rest, start;
  double session_ms = 0;            // the CaptureSession's start: stop, load, start both devices
  std::vector<double> view_ms;      // capture(), call to return
  std::vector<double> overhead_ms;  // of it, outside every pattern's show-to-grabbed
};

double ms(std::int64_t ns) {
  return double(ns) / 1e6;
}

// `views` captures of the default sequence in one session, host-stepped with software trigger,
// from the Aravis camera and the simcam's projector, as gridscand drives them (no stage, no
// decode).
PatternTiming timePatterns(int views) {
  const std::unique_ptr<drivers::Projector> projector =
      drivers::makeProjector(std::string("simcam:") + kSimcamAddress);
  const std::unique_ptr<drivers::Camera> camera =
      drivers::makeCamera(std::string("aravis:") + kSimcamAddress);
  const PatternSequence sequence;
  acquisition::CaptureOptions options;
  options.frame_timeout = std::chrono::milliseconds(10000);
  PatternTiming timing;
  const auto begun = Clock::now();
  acquisition::CaptureSession session(*projector, *camera, sequence, options);
  timing.session_ms = std::chrono::duration<double, std::milli>(Clock::now() - begun).count();
  for (int view = 0; view < views; ++view) {
    std::vector<acquisition::FrameRecord> records;
    const auto start = Clock::now();
    session.capture({}, &records);
    const double view_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    double in_patterns = 0;
    for (std::size_t k = 0; k < records.size(); ++k) {
      const acquisition::FrameRecord& r = records[k];
      Steps& steps = k > 0 ? timing.rest : view > 0 ? timing.first : timing.start;
      const std::int64_t begin = k == 0 ? r.shown_ns : records[k - 1].grabbed_ns;
      if (k > 0) steps.show.push_back(ms(r.shown_ns - begin));
      steps.trigger.push_back(ms(r.triggered_ns - r.shown_ns));
      steps.to_exposure.push_back(ms(r.device_timestamp_ns - r.triggered_ns));
      steps.to_arrival.push_back(ms(r.host_timestamp_ns - r.device_timestamp_ns));
      steps.to_grabbed.push_back(ms(r.grabbed_ns - r.host_timestamp_ns));
      in_patterns += ms(r.grabbed_ns - begin);
    }
    timing.view_ms.push_back(view_ms);
    timing.overhead_ms.push_back(view_ms - in_patterns);
  }
  session.stop();
  return timing;
}

std::string stepsText(const Steps& s) {
  const std::string show = s.show.empty() ? "" : format("show %.2f, ", mean(s.show));
  return format(
      "%strigger %.2f, trigger to exposure %.1f, exposure to arrival %.1f, arrival to "
      "grabbed %.1f ms",
      show.c_str(), mean(s.trigger), mean(s.to_exposure), mean(s.to_arrival), mean(s.to_grabbed));
}

int run(const char* out_path) {
  const std::filesystem::path logs = std::filesystem::path(out_path).parent_path() / "scan-logs";
  std::filesystem::remove_all(logs);
  std::filesystem::create_directories(logs);
  const std::string scene = "part:views=" + std::to_string(kViews);

  const AddressLock lock;
  const auto simcam = startSimcam(GRIDSCAN_BENCH_SIMCAM, {"--serial", "BENCH", "--scene", scene},
                                  (logs / "simcam.log").string());
  Run camera;
  std::vector<double> camera_fps;
  // Per level, over the rounds.
  struct Scans {
    std::vector<double> rate, capture_ms, decode_ms, store_ms, patch_bytes;
    double stored = 0, seconds = 0;
    std::string failures;
  };
  Scans scans[std::size(kLevels)];
  int patterns = 0;
  for (int round = 0; round < kRounds; ++round) {
    prepareDevice(kSensor, 1000);  // as fast as the simcam makes frames
    const Run alone = runBackend(simcam->pid(), kCameraSeconds);
    if (alone.frames == 0) throw std::runtime_error("the camera alone delivered no frame");
    camera += alone;
    camera_fps.push_back(alone.frames / alone.seconds);

    for (std::size_t l = 0; l < std::size(kLevels); ++l) {
      DaemonProcess daemon(GRIDSCAN_BENCH_GRIDSCAND,
                           logs / format("daemon-%d-zstd%d", round, kLevels[l]),
                           {.scene = scene, .zstd_level = kLevels[l]});
      const Scan scan = scanOnce(daemon);
      daemon.stop();
      patterns = scan.patterns;
      Scans& s = scans[l];
      s.rate.push_back(scan.stored / scan.seconds);
      s.stored += scan.stored, s.seconds += scan.seconds;
      if (!scan.error.empty())
        s.failures += format("; scan %d stored %d of %d views: %s", round + 1, scan.stored, kViews,
                             scan.error.c_str());
      s.capture_ms.insert(s.capture_ms.end(), scan.capture_ms.begin(), scan.capture_ms.end());
      s.decode_ms.insert(s.decode_ms.end(), scan.decode_ms.begin(), scan.decode_ms.end());
      s.store_ms.insert(s.store_ms.end(), scan.store_ms.begin(), scan.store_ms.end());
      s.patch_bytes.push_back(scan.patch_bytes);
    }
  }

  const PatternTiming steps = timePatterns(kViews);

  const double fps = camera.frames / camera.seconds;
  const double alone_views = fps / patterns;
  const Scans& main = scans[0];
  const double views = main.stored / main.seconds;
  const double per_view_ms = 1e3 / views;
  Report report("scan");
  const std::string setting = format(
      "gridscan-simcam at 1280x1024 Mono8 serving %s on 127.0.0.1; a loaded %u-core box that "
      "simcam, daemon and bench share",
      scene.c_str(), std::thread::hardware_concurrency());
  report.add(
      {"views per second end to end", views, "views/s", "camera alone: frames/s / patterns",
       alone_views,
       format("gridscand (Aravis camera triggered by software for each pattern, the simcam's "
              "projector, the sim stage) scanning %d views of %d patterns, from the scan request "
              "to scan_done, store.zstd_level %d (the default); views stored over time in %d "
              "scans (each: %s views/s); the peer: the Aravis "
              "backend free-running from the same simcam with no decode, %.1f frames/s over "
              "%d s runs taking turns with the scans, / %d. Higher is better, a ratio above 1 "
              "favours the peer. Goal: at least %.0f%% of the camera alone, every scan whole: "
              "%.0f%%, %s%s; %s",
              kViews, patterns, kLevels[0], kRounds, listed(main.rate).c_str(), fps, kCameraSeconds,
              patterns, 100 * kGoal, 100 * views / alone_views,
              views >= kGoal * alone_views && main.failures.empty() ? "met" : "NOT met",
              main.failures.c_str(), setting.c_str())});
  for (std::size_t l = 1; l < std::size(kLevels); ++l) {
    const Scans& s = scans[l];
    const double v = s.stored / s.seconds;
    report.add(
        {format("views per second, store.zstd_level %d", kLevels[l]), v, "views/s",
         "camera alone: frames/s / patterns", alone_views,
         format("as above, in the same rounds, with the store's zstd at level %d: %.0f%% "
                "of the camera alone (each: %s views/s)%s",
                kLevels[l], 100 * v / alone_views, listed(s.rate).c_str(), s.failures.c_str())});
  }
  for (std::size_t l = 0; l < std::size(kLevels); ++l) {
    const Scans& s = scans[l];
    report.add({format("store a patch, zstd level %d", kLevels[l]), mean(s.store_ms), "ms", "",
                std::nullopt,
                format("the store thread's encode and write of a patch (view_done's store_ms), "
                       "mean over %zu views, beside the decode's %.0f ms; %.2f MB a patch on "
                       "disk",
                       s.store_ms.size(), mean(s.decode_ms), mean(s.patch_bytes) / 1e6)});
  }
  report.add({"camera alone", fps, "frames/s", "", std::nullopt,
              format("the Aravis backend free-running (1000 Hz asked: all the simcam makes), "
                     "each frame copied out and nothing else; runs: %s frames/s; "
                     "%.0f frames lost, broken or timed out; the simcam used %.0f%% of a core",
                     listed(camera_fps, "%.1f").c_str(), camera.broken,
                     100 * camera.simcam_cpu_s / camera.seconds)});
  report.add({"time a view end to end", per_view_ms, "ms", "camera alone: patterns / (frames/s)",
              1e3 / alone_views,
              format("the daemon's own times, mean over the %zu views: capture %.0f ms (the "
                     "stage's move and the %d frames, host-stepped: show, trigger, grab each), "
                     "decode %.0f ms and store %.0f ms (each on a thread of its own, overlapped "
                     "with the next view's capture), zstd level %d",
                     main.capture_ms.size(), mean(main.capture_ms), patterns, mean(main.decode_ms),
                     mean(main.store_ms), kLevels[0])});
  double pattern_ms = 0;
  for (const auto* v : {&steps.rest.show, &steps.rest.trigger, &steps.rest.to_exposure,
                        &steps.rest.to_arrival, &steps.rest.to_grabbed})
    pattern_ms += mean(*v);
  report.add({"time a pattern, host-stepped", pattern_ms, "ms", "camera alone: 1 / (frames/s)",
              1e3 / fps,
              format("the acquisition library alone (one CaptureSession: no daemon, stage or "
                     "decode) from the same devices, %d views, patterns 1 to 11: %s; pattern 0 "
                     "of views 1 on (after the previous view): %s; of view 0 (after the "
                     "devices' start): %s. Host times from FrameRecord, the exposure from the "
                     "simcam's stamp (host CLOCK_REALTIME at its render's start)",
                     kViews, stepsText(steps.rest).c_str(), stepsText(steps.first).c_str(),
                     stepsText(steps.start).c_str())});
  report.add({"a view's cost beyond its patterns", mean(steps.overhead_ms), "ms", "", std::nullopt,
              format("CaptureSession::capture's time (%.0f ms a view, mean of %d) less each "
                     "pattern's show-to-grabbed (draining the camera, the frame set); the "
                     "session's start, once a scan (stopping, loading, starting both devices: a "
                     "new Aravis stream), %.0f ms",
                     mean(steps.view_ms), kViews, steps.session_ms)});
  report.write(out_path);
  return 0;
}

}  // namespace
}  // namespace gridscan::bench

int main(int argc, char** argv) {
  return gridscan::bench::suiteMain(argc, argv, "bench_scan", gridscan::bench::run);
}

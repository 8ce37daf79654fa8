#include "bench/daemon/daemon_process.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "pipeline/io/calibration_file.h"
#include "sim/scaled_sensor.h"

namespace gridscan::bench {

using Clock = std::chrono::steady_clock;

DaemonProcess::DaemonProcess(const std::string& program, const std::filesystem::path& dir_in,
                             const DaemonSetup& setup) {
  std::filesystem::create_directories(dir_in);
  const std::filesystem::path dir = std::filesystem::absolute(dir_in);
  const std::filesystem::path rig = dir / "rig.json", config = dir / "gridscand.toml";
  saveRig(rig, sim::withSensor({}, setup.width, setup.height).model());
  control_endpoint_ = "ipc://" + (dir / "control").string();
  std::ofstream toml(config);
  toml << "[devices]\ncamera = \"aravis:127.0.0.1\"\nprojector = \"simcam:127.0.0.1\"\n"
       << "stage = \"sim\"\ncalibration = \"" << rig.string() << "\"\n\n"
       << "[simulation]\nscene = \"" << setup.scene << "\"\nsensor = [" << setup.width << ", "
       << setup.height << "]\n\n"
       << "[scan]\nframe_timeout_ms = 10000\n\n"
       << "[store]\ndirectory = \"" << (dir / "spool").string() << "\"\n"
       << (setup.zstd_level ? "zstd_level = " + std::to_string(setup.zstd_level) + "\n" : "")
       << "\n"
       << "[server]\ncontrol = [\"" << control_endpoint_ << "\"]\n"
       << "stream = [\"tcp://127.0.0.1:*\"]\nruntime_directory = \"" << dir.string() << "\"\n";
  toml.close();
  if (!toml) throw std::runtime_error("cannot write " + config.string());

  process_ = std::make_unique<testing::ChildProcess>(
      program, std::vector<std::string>{"--config", config.string()},
      (dir / "gridscand.log").string());
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (process_->output().find("gridscand: control on") == std::string::npos) {
    if (!process_->running())
      throw std::runtime_error("gridscand exited before it served:\n" + process_->output());
    if (Clock::now() > deadline)
      throw std::runtime_error("gridscand did not serve within 60 s:\n" + process_->output());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  control_ = std::make_unique<client::Client>(control_endpoint_, std::chrono::seconds(30));
  stream_endpoint_ = client::streamEndpointFor(control_->status(), "tcp://");
}

void DaemonProcess::stop() {
  if (stopped_) return;
  stopped_ = true;
  control_.reset();
  const int status = process_->stop(std::chrono::seconds(30));
  if (status != 0)
    throw std::runtime_error("gridscand exited with status " + std::to_string(status) + ":\n" +
                             process_->output());
}

DaemonProcess::~DaemonProcess() {
  try {
    stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench: %s\n", e.what());
  }
}

TimedScan timedScan(client::Client& control, int views, std::chrono::milliseconds poll) {
  TimedScan scan;
  const std::uint64_t published0 = control.status()["published"];
  const auto start = Clock::now();
  scan.scan_id = control.scan(views);
  // A view takes about a second here; far more is a hung daemon, not a slow one.
  const auto deadline = start + std::chrono::seconds(30 + 30 * views);
  for (;;) {
    if (Clock::now() > deadline)
      throw std::runtime_error("scan " + std::to_string(scan.scan_id) + " of " +
                               std::to_string(views) + " views did not end in time");
    const nlohmann::json status = control.status();
    const nlohmann::json& last = status["last_scan"];
    if (status["scan"].is_null() && !last.is_null() && last["id"] == scan.scan_id) {
      scan.seconds = std::chrono::duration<double>(Clock::now() - start).count();
      scan.stored = last["stored"];
      scan.published = status["published"].get<std::uint64_t>() - published0;
      if (last["failed"].get<bool>() || scan.stored != views)
        scan.error = "scan " + std::to_string(scan.scan_id) + " stored " +
                     std::to_string(scan.stored) + " of " + std::to_string(views) +
                     " views: " + status["last_error"].get<std::string>();
      return scan;
    }
    std::this_thread::sleep_for(poll);
  }
}

}  // namespace gridscan::bench

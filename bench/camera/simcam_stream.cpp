#include "bench/camera/simcam_stream.h"

#include <arv.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "drivers/camera/aravis/glib_handles.h"
#include "drivers/factory.h"
#include "pipeline/core/error.h"

namespace gridscan::bench {

using Clock = std::chrono::steady_clock;

AddressLock::AddressLock() {
  const std::string path = std::string("/tmp/gridscan-gige-") + kSimcamAddress + ".lock";
  fd_ = open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0 || flock(fd_, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + path);
}

AddressLock::~AddressLock() {
  close(fd_);
}

std::unique_ptr<testing::ChildProcess> startSimcam(const std::string& program,
                                                   const std::vector<std::string>& args,
                                                   const std::string& log_path, int timeout_s) {
  std::vector<std::string> all{"--interface", kSimcamAddress};
  all.insert(all.end(), args.begin(), args.end());
  auto simcam = std::make_unique<testing::ChildProcess>(program, all, log_path);
  const auto deadline = Clock::now() + std::chrono::seconds(timeout_s);
  while (simcam->output().find("gridscan-simcam: serving") == std::string::npos) {
    if (!simcam->running())
      throw std::runtime_error("gridscan-simcam exited before it served:\n" + simcam->output());
    if (Clock::now() > deadline)
      throw std::runtime_error("gridscan-simcam did not serve within " + std::to_string(timeout_s) +
                               " s:\n" + simcam->output());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return simcam;
}

double cpuSeconds(int who) {
  rusage usage{};
  getrusage(who, &usage);
  auto seconds = [](const timeval& t) { return double(t.tv_sec) + double(t.tv_usec) * 1e-6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double processCpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // after "pid (comm) "
  std::string field;
  double ticks = 0;
  for (int i = 3; fields >> field && i <= 15; ++i)  // fields 14 and 15: utime, stime
    if (i >= 14) ticks += std::stod(field);
  return ticks / double(sysconf(_SC_CLK_TCK));
}

Run& operator+=(Run& a, const Run& b) {
  a.seconds += b.seconds, a.frames += b.frames, a.cpu_s += b.cpu_s;
  a.simcam_cpu_s += b.simcam_cpu_s, a.broken += b.broken;
  return a;
}

void prepareDevice(const drivers::SensorSize& sensor, double rate_hz) {
  drivers::GErrorSink err;
  drivers::GObjectPtr<ArvCamera> camera(arv_camera_new(kSimcamAddress, err.out()));
  err.check(kSimcamAddress, "opening");
  arv_camera_clear_triggers(camera.get(), err.out());
  err.check(kSimcamAddress, "clearing triggers");
  arv_camera_set_pixel_format_from_string(camera.get(), "Mono8", err.out());
  err.check(kSimcamAddress, "setting Mono8");
  arv_camera_set_region(camera.get(), 0, 0, sensor.width, sensor.height, err.out());
  err.check(kSimcamAddress, "setting the region");
  arv_camera_set_frame_rate(camera.get(), rate_hz, err.out());
  err.check(kSimcamAddress, "setting the frame rate");
}

Run runBackend(pid_t simcam, int seconds) {
  Run run;
  const double cpu0 = cpuSeconds(RUSAGE_SELF), simcam0 = processCpuSeconds(simcam);
  {
    const auto camera = drivers::makeCamera(std::string("aravis:") + kSimcamAddress);
    drivers::CameraConfig config = camera->config();
    config.trigger_mode = drivers::TriggerMode::FreeRun;
    config.pixel_format = PixelFormat::Mono8;
    camera->configure(config);
    camera->start();
    const auto start = Clock::now(), end = start + std::chrono::seconds(seconds);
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

}  // namespace gridscan::bench

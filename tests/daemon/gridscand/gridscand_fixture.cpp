#include "tests/daemon/gridscand/gridscand_fixture.h"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sim/rig_spec.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"
#include "tests/support/test_environment.h"

namespace gridscan::testing {

NotifySocket::NotifySocket(std::filesystem::path path) : path_(std::move(path)) {
  std::filesystem::remove(path_);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path_.string().size() >= sizeof address.sun_path)
    throw std::runtime_error(path_.string() + ": too long for a unix socket");
  std::strcpy(address.sun_path, path_.c_str());
  if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0)
    throw std::runtime_error(path_.string() + ": cannot bind: " + std::strerror(errno));
  stop_fd_ = ::eventfd(0, EFD_CLOEXEC);
  reader_ = std::thread([this] { read(); });
}

NotifySocket::~NotifySocket() {
  const std::uint64_t one = 1;
  if (::write(stop_fd_, &one, sizeof one) != sizeof one) std::abort();
  reader_.join();
  ::close(fd_);
  ::close(stop_fd_);
  std::filesystem::remove(path_);
}

void NotifySocket::read() {
  for (;;) {
    pollfd p[2] = {{fd_, POLLIN, 0}, {stop_fd_, POLLIN, 0}};
    if (::poll(p, 2, -1) < 0 || (p[1].revents & POLLIN)) return;
    char buffer[4096];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n < 0) continue;
    std::lock_guard lock(mutex_);
    received_.emplace_back(buffer, std::size_t(n));
    arrived_.notify_all();
  }
}

std::vector<std::string> NotifySocket::received() const {
  std::lock_guard lock(mutex_);
  return received_;
}

bool NotifySocket::waitFor(const std::string& line, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return arrived_.wait_for(lock, timeout, [&] {
    for (; matched_ < received_.size(); ++matched_) {
      std::istringstream lines(received_[matched_]);
      for (std::string l; std::getline(lines, l);)
        if (l == line) {
          ++matched_;
          return true;
        }
    }
    return false;
  });
}

bool waitUntilIdle(client::Client& daemon) {
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (std::chrono::steady_clock::now() < deadline) {
    if (daemon.status()["state"] == "idle") return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

std::uint64_t scanAndWait(client::Client& daemon, int views) {
  const std::uint64_t id = daemon.scan(views);
  return waitUntilIdle(daemon) ? id : 0;
}

std::string testConfig(const std::filesystem::path& dir, const std::filesystem::path& sockets,
                       bool tcp, const std::string& store, const std::string& simulation) {
  const std::string more = tcp ? ", \"tcp://127.0.0.1:*\"" : "";
  return "[simulation]\nsensor = [" + std::to_string(kSensorWidth) + ", " +
         std::to_string(kSensorHeight) + "]\n" + simulation + "[store]\ndirectory = \"" +
         (dir / "spool").string() + "\"\n" + store + "[server]\ncontrol = [\"ipc://" +
         (sockets / "control").string() + "\"" + more + "]\nstream = [\"ipc://" +
         (sockets / "stream").string() + "\"" + more + "]\n";
}

Daemon::Daemon(const std::filesystem::path& dir, const std::string& extra, long watchdog_usec,
               bool expect_ready, bool tcp, const std::string& store, const std::string& simulation)
    : dir_(dir) {
  char sockets[] = "/tmp/gridscand-test-XXXXXX";
  if (!::mkdtemp(sockets)) throw std::runtime_error("cannot make a directory in /tmp");
  sockets_ = sockets;
  std::ofstream(config()) << testConfig(dir, sockets_, tcp, store, simulation) << extra;
  notify_ = std::make_unique<NotifySocket>(sockets_ / "notify");
  ::setenv("NOTIFY_SOCKET", notify_->path().c_str(), 1);
  if (watchdog_usec > 0) ::setenv("WATCHDOG_USEC", std::to_string(watchdog_usec).c_str(), 1);
  process_ = std::make_unique<ChildProcess>(daemonExecutable(),
                                            std::vector<std::string>{"--config", config().string()},
                                            (dir / "gridscand.log").string());
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (!ready_ && std::chrono::steady_clock::now() < deadline) {
    ready_ = notify_->waitFor("READY=1", std::chrono::milliseconds(200));
    if (!ready_ && !process_->running()) break;
  }
  if (expect_ready) {
    EXPECT_TRUE(ready_) << "gridscand never said READY=1; its output:\n" << process_->output();
  }
}

Daemon::~Daemon() {
  process_.reset();
  notify_.reset();
  std::filesystem::remove_all(sockets_);
}

namespace {

int sceneView(std::uint32_t view, int views) {
  return int(view) * kSceneViews / views;
}

}  // namespace

Pose truthPose(std::uint32_t view, int views) {
  return sim::namedScene("part").view(sceneView(view, views));
}

TruthComparison compareWithTruth(const DepthPatch& patch, int views) {
  const sim::RigSpec rig = sim::withSensor(sim::RigSpec{}, kSensorWidth, kSensorHeight);
  const sim::ViewRenderer renderer(rig, sim::namedScene("part"),
                                   sceneView(patch.metadata().view, views));
  const Grid<float>& truth = renderer.truth().depth.depth();
  TruthComparison c;
  double sum2 = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const bool t = !std::isnan(truth[i]), d = !std::isnan(patch.depth()[i]);
    c.truth_valid += t;
    c.decoded_only += d && !t;
    if (t && d) {
      ++c.both;
      const double e = double(patch.depth()[i]) - double(truth[i]);
      sum2 += e * e;
    }
  }
  c.rms_mm = c.both ? std::sqrt(sum2 / double(c.both)) : NAN;
  return c;
}

}  // namespace gridscan::testing

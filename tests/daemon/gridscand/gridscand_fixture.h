// A gridscand under test: a config of its own (the simulated rig at 320x256, a spool and ipc://
// sockets in the test's directory), started with a real NOTIFY_SOCKET that the test binds, and
// ready once it said READY=1 there. Also the simulator's truth for a scan's views.
#pragma once

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "clients/client/client.h"
#include "pipeline/core/depth_patch.h"
#include "tests/support/child_process.h"

namespace gridscan::testing {

// Long enough for anything to happen on a loaded machine; reaching it fails the test rather
// than hanging it. No assertion is about speed.
inline constexpr std::chrono::milliseconds kPatience{120000};

inline constexpr int kSensorWidth = 320;
inline constexpr int kSensorHeight = 256;
inline constexpr int kSceneViews = 8;  // the part scene's turntable

// A unix datagram socket the test binds, as systemd binds $NOTIFY_SOCKET. A thread reads it all
// the time, as systemd does: the kernel queues only a few datagrams (net.unix.max_dgram_qlen),
// and a sender blocks once they are not read.
class NotifySocket {
 public:
  explicit NotifySocket(std::filesystem::path path);
  ~NotifySocket();
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  // Waits for a datagram, after the one the last waitFor() matched, that has the line `line`
  // (e.g. "READY=1"); false when none came within `timeout`.
  bool waitFor(const std::string& line, std::chrono::milliseconds timeout = kPatience);
  // Every datagram so far.
  std::vector<std::string> received() const;
  const std::filesystem::path& path() const { return path_; }

 private:
  void read();

  std::filesystem::path path_;
  int fd_ = -1;
  int stop_fd_ = -1;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<std::string> received_;
  std::size_t matched_ = 0;  // datagrams before this index were looked at by waitFor()
  std::thread reader_;
};

class Daemon {
 public:
  // Writes <dir>/gridscand.toml (testConfig(dir, sockets), sockets in a fresh /tmp directory, then
  // `extra` TOML appended) and starts gridscand on it; `watchdog_usec` > 0 sets $WATCHDOG_USEC as
  // systemd's WatchdogSec= does. Waits for READY=1 or the daemon's exit; unless `expect_ready` is
  // false, no READY=1 fails the test with the daemon's output.
  // `tcp` adds tcp://127.0.0.1:* (a free port) to both sockets' endpoints; `store` and
  // `simulation` are TOML appended to the config's [store] and [simulation] tables.
  explicit Daemon(const std::filesystem::path& dir, const std::string& extra = "",
                  long watchdog_usec = 0, bool expect_ready = true, bool tcp = false,
                  const std::string& store = "", const std::string& simulation = "");

  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  std::string control() const { return "ipc://" + (sockets_ / "control").string(); }
  std::string stream() const { return "ipc://" + (sockets_ / "stream").string(); }
  std::filesystem::path spool() const { return dir_ / "spool"; }
  std::filesystem::path config() const { return dir_ / "gridscand.toml"; }
  ChildProcess& process() { return *process_; }
  NotifySocket& notify() { return *notify_; }
  bool ready() const { return ready_; }

 private:
  std::filesystem::path dir_;
  // Unix socket paths are short (108 bytes), so the sockets live in a directory of their own.
  std::filesystem::path sockets_;
  std::unique_ptr<NotifySocket> notify_;
  std::unique_ptr<ChildProcess> process_;
  bool ready_ = false;
};

// Asks the status every 100 ms until the daemon is idle; false if it never was within kPatience.
bool waitUntilIdle(client::Client& daemon);
// A scan of `views` views, waited for; its id, or 0 if it never ended.
std::uint64_t scanAndWait(client::Client& daemon, int views);

// The test config's text for a spool in `dir` and sockets in `sockets`, `store` and `simulation`
// appended to its [store] and [simulation] tables.
std::string testConfig(const std::filesystem::path& dir, const std::filesystem::path& sockets,
                       bool tcp = false, const std::string& store = "",
                       const std::string& simulation = "");

// A patch's depth against the simulator's truth for view `view` of an N-view scan (the part
// scene's view view * 8 / N).
struct TruthComparison {
  std::size_t truth_valid = 0;
  std::size_t both = 0;
  std::size_t decoded_only = 0;
  double rms_mm = 0;
};
TruthComparison compareWithTruth(const DepthPatch& patch, int views);
// The camera pose of that view: what the simulated stage gives as its pose guess.
Pose truthPose(std::uint32_t view, int views);

}  // namespace gridscan::testing

// `gridscan process --from` against a scripted daemon (the protocol's two sockets, served here
// over ipc by the test itself), so that the stream loses and reorders exactly what the test says,
// which a real gridscand's stream does only under load: view 0 stored before the client came (it
// must list and fetch it), view 2's patch before view 1 (which must wait), view 1's patch lost but
// its view_done sent (fetched by id), view 0's patch sent again (taken once), view 3 and the
// scan_done lost altogether (the status says the scan ended, the last list names the gap, fetched
// by id). The mesh must be the folder form's of the same four patches, byte for byte; and an
// error event of the scan ends the command with no mesh.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "pipeline/io/gsp_file.h"
#include "pipeline/io/gsp_format.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/plane_views.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::uint64_t kScan = 7;
constexpr int kViews = 4;

std::uint64_t patchId(int view) {
  return 101 + std::uint64_t(view);
}

DepthPatch scanView(int view) {
  DepthPatch patch = planeView(view, kScan);
  patch.metadata().patch_id = patchId(view);
  return patch;
}

// The daemon's side of docs/protocol.md for one running scan, with a stream that follows a script
// once the client has subscribed to both topics (an XPUB sees the subscriptions) and fetched the
// view the first list named.
class ScriptedDaemon {
 public:
  // `fail`: the script is view 2's patch, then an error event that ends the scan.
  explicit ScriptedDaemon(bool fail) : fail_(fail) {
    char dir[] = "/tmp/gridscan-scripted-XXXXXX";
    if (!::mkdtemp(dir)) throw std::runtime_error("cannot make a directory in /tmp");
    dir_ = dir;
    // What a client that has gone never read must not hold up the end.
    control_.set(zmq::sockopt::linger, 0);
    stream_.set(zmq::sockopt::linger, 0);
    control_.bind(control());
    stream_.bind(stream());
    for (int view = 0; view < kViews; ++view) encoded_.push_back(encodePatch(scanView(view)));
    thread_ = std::thread([this] { serve(); });
  }
  ~ScriptedDaemon() {
    stop_ = true;
    thread_.join();
    fs::remove_all(dir_);
  }

  std::string control() const { return "ipc://" + (dir_ / "control").string(); }
  std::string stream() const { return "ipc://" + (dir_ / "stream").string(); }
  // The ids the client asked for with get, in order.
  std::vector<std::uint64_t> gets() {
    std::lock_guard lock(mutex_);
    return gets_;
  }

 private:
  void serve() {
    while (!stop_) {
      zmq::pollitem_t items[] = {{control_.handle(), 0, ZMQ_POLLIN, 0},
                                 {stream_.handle(), 0, ZMQ_POLLIN, 0}};
      zmq::poll(items, 2, std::chrono::milliseconds(50));
      if (items[1].revents & ZMQ_POLLIN) {
        zmq::message_t subscription;
        if (stream_.recv(subscription) && subscription.size() > 0 &&
            subscription.data<char>()[0] == 1)
          topics_.insert(subscription.to_string().substr(1));
      }
      if (items[0].revents & ZMQ_POLLIN) answer();
      if (!published_ && topics_.size() == 2 && fetched_first_) publish();
    }
  }

  void answer() {
    zmq::message_t request_frame;
    if (!control_.recv(request_frame)) return;
    const json request = json::parse(request_frame.to_string());
    const std::string command = request["command"];
    json reply = {{"protocol", 1}};
    const EncodedPatch* patch = nullptr;
    if (command == "status") {
      const json scan = {{"id", kScan},        {"views", kViews},    {"stored", kViews},
                         {"captured", kViews}, {"cancelled", false}, {"failed", fail_}};
      reply["status"] = {{"state", published_ ? "idle" : "scanning"},
                         {"scan", published_ ? json(nullptr) : scan},
                         {"last_scan", published_ ? scan : json(nullptr)},
                         {"last_error", fail_ ? "camera: gone" : ""},
                         {"endpoints", {{"control", {control()}}, {"stream", {stream()}}}}};
    } else if (command == "list") {
      reply["patches"] = json::array();
      for (int view = 0; view < (published_ ? kViews : 1); ++view)
        reply["patches"].push_back({{"id", patchId(view)}, {"scan_id", kScan}, {"view", view}});
    } else if (command == "get") {
      const std::uint64_t id = request["id"];
      {
        std::lock_guard lock(mutex_);
        gets_.push_back(id);
      }
      fetched_first_ = true;
      patch = &encoded_[id - patchId(0)];
      reply["patch"] = {{"id", id}, {"scan_id", kScan}, {"view", id - patchId(0)}};
    } else {
      reply["error"] = {{"code", "unknown_command"}, {"message", command}};
    }
    const std::string text = reply.dump();
    control_.send(zmq::buffer(text), patch ? zmq::send_flags::sndmore : zmq::send_flags::none);
    if (patch) send(control_, *patch);
  }

  // A patch's .gsp header and payloads, the last frame ending the message.
  static void send(zmq::socket_t& socket, const EncodedPatch& patch) {
    socket.send(zmq::buffer(patch.header), zmq::send_flags::sndmore);
    for (std::size_t i = 0; i < patch.channels.size(); ++i)
      socket.send(zmq::buffer(patch.channels[i]),
                  i + 1 < patch.channels.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }

  void publishPatch(int view) {
    stream_.send(zmq::str_buffer("patch"), zmq::send_flags::sndmore);
    send(stream_, encoded_[std::size_t(view)]);
  }
  void publishEvent(json event) {
    event["protocol"] = 1;
    event["scan_id"] = kScan;
    const std::string text = event.dump();
    stream_.send(zmq::str_buffer("event"), zmq::send_flags::sndmore);
    stream_.send(zmq::buffer(text));
  }
  void viewDone(int view) {
    publishEvent({{"event", "view_done"}, {"view", view}, {"patch_id", patchId(view)}});
  }

  void publish() {
    publishPatch(2);
    if (fail_) {
      publishEvent(
          {{"event", "error"}, {"code", "device_error"}, {"view", 3}, {"message", "camera: gone"}});
    } else {
      viewDone(1);  // its patch lost
      viewDone(2);
      publishPatch(0);  // listed already
    }
    published_ = true;
  }

  bool fail_;
  fs::path dir_;
  zmq::context_t context_;
  zmq::socket_t control_{context_, zmq::socket_type::rep};
  zmq::socket_t stream_{context_, zmq::socket_type::xpub};
  std::vector<EncodedPatch> encoded_;
  std::set<std::string> topics_;
  bool fetched_first_ = false, published_ = false;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<std::uint64_t> gets_;
  std::thread thread_;
};

TEST(ProcessLive, WhatTheStreamLosesIsFetchedByIdAndNothingIsTakenTwice) {
  const fs::path dir = freshTestDir();
  const fs::path live_ply = dir / "live.ply", folder_ply = dir / "folder.ply";
  RunResult live;
  std::vector<std::uint64_t> gets;
  {
    ScriptedDaemon daemon(false);
    live = runGridscan({"process", "--from", daemon.control(), "--scan", std::to_string(kScan),
                        "-o", live_ply.string(), "--threads", "2"},
                       dir / "live");
    gets = daemon.gets();
  }
  ASSERT_EQ(live.status, 0) << live.out << live.err;
  EXPECT_CONTAINS(live.out, "  received     4 views (0.08 million points) in ");
  EXPECT_CONTAINS(live.out,
                  " s: 1 listed at the start, 1 from the stream, 2 fetched by id where the stream "
                  "missed them");
  EXPECT_EQ(gets, (std::vector<std::uint64_t>{patchId(0), patchId(1), patchId(3)}));

  fs::create_directories(dir / "scan");
  for (int view = 0; view < kViews; ++view)
    writePatchFile(dir / "scan" / ("view" + std::to_string(view) + ".gsp"), scanView(view));
  const RunResult folder =
      runGridscan({"process", (dir / "scan").string(), "-o", folder_ply.string(), "--threads", "2"},
                  dir / "folder");
  ASSERT_EQ(folder.status, 0) << folder.out << folder.err;
  // In view order, each once: the same chain, overlaps and merge, the same file.
  const std::string live_bytes = slurp(live_ply), folder_bytes = slurp(folder_ply);
  EXPECT_EQ(live_bytes.size(), folder_bytes.size());
  EXPECT_TRUE(live_bytes == folder_bytes) << "the two PLY files differ";

  const fs::path failed_ply = dir / "failed.ply";
  ScriptedDaemon failing(true);
  const RunResult failed = runGridscan({"process", "--from", failing.control(), "--scan",
                                        std::to_string(kScan), "-o", failed_ply.string()},
                                       dir / "failed");
  EXPECT_EQ(failed.status, 1);
  EXPECT_EQ(failed.err,
            "gridscan: scan 7: the daemon reported device_error on view 3: camera: gone; no mesh "
            "written\n");
  EXPECT_FALSE(fs::exists(failed_ply));
}

}  // namespace
}  // namespace gridscan::testing

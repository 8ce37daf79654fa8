#include "clients/cli/live_scan.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "clients/cli/decode_summary.h"
#include "clients/cli/merge_stages.h"
#include "clients/cli/progress_line.h"
#include "pipeline/core/error.h"

namespace gridscan::cli {
namespace {

using nlohmann::json;

// How long to wait for a stream message before asking the status whether the scan still runs:
// an event the stream lost (its scan_done too) must not leave the client waiting.
constexpr std::chrono::milliseconds kEventWait{1000};

bool isScan(const json& scan, std::uint64_t id) {
  return scan.is_object() && scan["id"] == id;
}

// How a scan ended, from its scan_done event or the status's last_scan; all zero for a scan older
// than the daemon's last, of which it says no more.
struct ScanEnd {
  bool cancelled = false;
  bool failed = false;
  int stored = 0;
  int views = 0;
};

ScanEnd endFrom(const json& scan) {
  return {.cancelled = scan["cancelled"].get<bool>(),
          .failed = scan["failed"].get<bool>(),
          .stored = scan["stored"].get<int>(),
          .views = scan["views"].get<int>()};
}

ScanEnd endFromStatus(const json& status, std::uint64_t id) {
  return isScan(status["last_scan"], id) ? endFrom(status["last_scan"]) : ScanEnd{};
}

// The patches of one scan as they come from any path, each taken once and handed to the chain in
// view order: a view that comes before the one it follows waits for it (or for the scan's end).
class ScanPatches {
 public:
  ScanPatches(client::Client& daemon, std::uint64_t scan_id, int views, ViewChain& chain)
      : daemon_(daemon), scan_id_(scan_id), views_(views), chain_(chain), progress_("receive") {}

  // The counts of the patches taken, by the path they came on.
  struct Counts {
    int listed = 0;    // stored before the subscription reached the daemon: listed, fetched
    int streamed = 0;  // from the stream
    int fetched = 0;   // fetched by id: the stream lost them
  };

  bool has(std::uint64_t patch_id) const { return taken_.contains(patch_id); }

  void take(DepthPatch patch, int& count) {
    const std::uint64_t id = patch.metadata().patch_id;
    if (!taken_.insert(id).second) return;
    ++count;
    points_ += patch.validCount();
    const std::uint32_t view = patch.metadata().view;
    if (const auto it = waiting_.find(view); it != waiting_.end() || view < next_view_)
      throw Error("scan " + std::to_string(scan_id_) + ": patch " + std::to_string(id) +
                  " is view " + std::to_string(view) + ", which an earlier patch already was");
    waiting_.emplace(view, std::move(patch));
    progress_(taken_.size(), std::size_t(views_));
    // In view order: the chain aligns each view onto the one before it.
    while (!waiting_.empty() && waiting_.begin()->first == next_view_) {
      chain_.add(std::move(waiting_.begin()->second));
      waiting_.erase(waiting_.begin());
      ++next_view_;
    }
  }

  // Fetches patch `patch_id` by id unless it was taken already.
  void fetch(std::uint64_t patch_id, int& count) {
    if (has(patch_id)) return;
    try {
      take(daemon_.get(patch_id), count);
    } catch (const client::ProtocolError& e) {
      if (e.code() != "not_found") throw;
      throw Error("scan " + std::to_string(scan_id_) + ": patch " + std::to_string(patch_id) +
                  " left the store before it could be fetched (the store's retention: " +
                  "store.max_patches, store.max_bytes)");
    }
  }

  // The views that still wait for one before them (a view the scan did not store), in order.
  void flush() {
    for (auto& [view, patch] : waiting_) chain_.add(std::move(patch));
    waiting_.clear();
  }

  std::size_t taken() const { return taken_.size(); }
  std::size_t points() const { return points_; }
  Counts counts;

 private:
  client::Client& daemon_;
  std::uint64_t scan_id_;
  int views_;  // 0 when not known
  ViewChain& chain_;
  ProgressLine progress_;
  std::set<std::uint64_t> taken_;
  std::map<std::uint32_t, DepthPatch> waiting_;
  std::uint32_t next_view_ = 0;
  std::size_t points_ = 0;
};

// The error event of the scan, in words, for the error that ends the command.
std::string errorEvent(const json& event) {
  std::string text = event.value("code", "error");
  if (event.contains("view")) text += " on view " + std::to_string(event["view"].get<int>());
  return text + ": " + event.value("message", "");
}

// Reads the stream until the scan ends; what it lacks is fetched by id. The scan's end, or an
// Error for its error events.
ScanEnd readStream(client::Client& daemon, client::Subscriber& stream, std::uint64_t id,
                   ScanPatches& patches) {
  for (;;) {
    std::optional<client::StreamMessage> message = stream.next(kEventWait);
    if (!message) {
      const json status = daemon.status();
      if (!isScan(status["scan"], id)) return endFromStatus(status, id);
      continue;
    }
    if (auto* patch = std::get_if<DepthPatch>(&*message)) {
      if (patch->metadata().scan_id == id) patches.take(std::move(*patch), patches.counts.streamed);
      continue;
    }
    const json& event = std::get<json>(*message);
    if (event.value("scan_id", std::uint64_t(0)) != id) continue;
    const std::string kind = event.value("event", "");
    if (kind == "view_done") patches.fetch(event["patch_id"], patches.counts.fetched);
    if (kind == "error")
      throw Error("scan " + std::to_string(id) + ": the daemon reported " + errorEvent(event) +
                  "; no mesh written");
    if (kind == "scan_done") return endFrom(event);
  }
}

// A scan that did not finish is not merged: what it stored is a part of what was asked for.
void checkEnd(const ScanEnd& end, std::uint64_t id, const json& status) {
  const std::string scan = "scan " + std::to_string(id);
  const std::string pull = " (gridscan pull --scan " + std::to_string(id) +
                           ", then gridscan process on the folder, merges what it stored)";
  if (end.cancelled)
    throw Error(scan + " was cancelled after " + std::to_string(end.stored) + " of " +
                std::to_string(end.views) + " views: no mesh written" + pull);
  if (end.failed)
    throw Error(scan + " failed (the daemon's last error: " + status.value("last_error", "") +
                "): no mesh written" + pull);
}

}  // namespace

void followScan(const LiveScanOptions& o, ViewChain& chain) {
  const auto start = std::chrono::steady_clock::now();
  client::Client daemon = connectTo(o.daemon);
  // Subscribed before anything is listed, so that a patch stored from here on is streamed or
  // listed, or both (taken once).
  client::Subscriber stream(client::streamEndpointFor(daemon.status(), o.daemon.endpoint), true,
                            curveKeys(o.daemon));
  const std::uint64_t id = o.scan_id ? *o.scan_id : daemon.scan(o.scan);
  json status = daemon.status();
  const bool running = isScan(status["scan"], id);
  const std::vector<json> listed = daemon.list(id);
  const std::string scan = "scan " + std::to_string(id);
  if (!running && listed.empty()) {
    if (isScan(status["last_scan"], id))
      throw Error(scan + " ended with no patch stored" +
                  (status["last_scan"]["cancelled"].get<bool>() ? " (cancelled)" : "") +
                  ": nothing to merge");
    throw Error(scan + ": " + o.daemon.endpoint +
                " has no such scan (none running, and no patch of it stored)");
  }
  const int views = running ? status["scan"]["views"].get<int>() : endFromStatus(status, id).views;
  std::printf("gridscan process: %s from %s, %s%s\n", scan.c_str(), o.daemon.endpoint.c_str(),
              views ? (std::to_string(views) + " views").c_str() : "its stored views",
              running ? ", each aligned as it is stored" : " (the scan had ended)");
  std::fflush(stdout);

  ScanPatches patches(daemon, id, views, chain);
  for (const json& entry : listed) patches.fetch(entry["id"], patches.counts.listed);
  const ScanEnd end = running ? readStream(daemon, stream, id, patches) : endFromStatus(status, id);
  status = daemon.status();
  checkEnd(end, id, status);
  // A gap the stream left (its view_done lost too) is stored all the same: list, fetch by id.
  for (const json& entry : daemon.list(id)) patches.fetch(entry["id"], patches.counts.fetched);
  patches.flush();
  std::printf(
      "  received     %zu views (%.2f million points) in %.1f s: %d listed at the start, %d from "
      "the stream, %d fetched by id where the stream missed them\n",
      patches.taken(), millions(patches.points()), secondsSince(start), patches.counts.listed,
      patches.counts.streamed, patches.counts.fetched);
}

}  // namespace gridscan::cli

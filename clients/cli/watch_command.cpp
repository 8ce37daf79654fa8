// `gridscan watch`: follows gridscand's stream, a line per view as its patch and view_done come,
// with what this subscriber lost. The stream drops live messages for a slow reader
// (docs/protocol.md), so the counts are the reader's own: a view_done whose patch did not come
// before it is a dropped patch, and a scan_done that says more views were stored than view_done
// events came counts the missing events.
#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <variant>

#include "clients/cli/commands.h"
#include "clients/cli/daemon_endpoint.h"
#include "clients/client/client.h"

namespace gridscan::cli {
namespace {

// How often to look for a message; watch itself waits without end unless --scans ends it.
constexpr std::chrono::milliseconds kPoll{500};

struct ScanTally {
  int views = 0;                       // from scan_started, 0 when it was missed
  int done = 0;                        // view_done events received
  std::uint64_t bytes = 0;             // patch payloads received
  std::optional<std::uint64_t> patch;  // the patch received since the last view_done
  int dropped_patches = 0;
  int errors = 0;
};

struct Totals {
  int scans = 0, views = 0, dropped_patches = 0, dropped_events = 0, errors = 0;
};

std::uint64_t payloadBytes(const DepthPatch& patch) {
  std::uint64_t bytes = patch.depth().size() * sizeof(float);
  if (patch.hasConfidence()) bytes += patch.depth().size() * sizeof(float);
  if (patch.hasTexture()) bytes += patch.depth().size() * sizeof(float);
  return bytes;
}

void watch(const DaemonOptions& options, int scans) {
  client::Client daemon = connectTo(options);
  const std::string endpoint = client::streamEndpointFor(daemon.status(), options.endpoint);
  client::Subscriber stream(endpoint, true, curveKeys(options));
  std::printf("watching %s (Ctrl-C stops)\n", endpoint.c_str());
  std::fflush(stdout);
  std::map<std::uint64_t, ScanTally> tallies;
  Totals totals;
  while (scans == 0 || totals.scans < scans) {
    const std::optional<client::StreamMessage> message = stream.next(kPoll);
    if (!message) continue;
    if (const auto* patch = std::get_if<DepthPatch>(&*message)) {
      ScanTally& t = tallies[patch->metadata().scan_id];
      t.patch = patch->metadata().patch_id;
      t.bytes += payloadBytes(*patch);
      continue;
    }
    const nlohmann::json& event = std::get<nlohmann::json>(*message);
    const std::uint64_t id = event.value("scan_id", std::uint64_t(0));
    ScanTally& t = tallies[id];
    const std::string kind = event.value("event", "");
    if (kind == "scan_started") {
      t.views = event["views"];
      std::printf("scan %llu started: %d views\n", static_cast<unsigned long long>(id), t.views);
    } else if (kind == "view_done") {
      ++t.done;
      const std::uint64_t patch_id = event["patch_id"];
      const bool got = t.patch == patch_id;
      t.dropped_patches += !got;
      t.patch.reset();
      std::printf("scan %llu view %d%s: patch %llu, %llu points, %s; dropped so far: %d patches\n",
                  static_cast<unsigned long long>(id), event["view"].get<int>(),
                  t.views ? (" of " + std::to_string(t.views)).c_str() : "",
                  static_cast<unsigned long long>(patch_id),
                  event["valid_count"].get<unsigned long long>(),
                  got ? "patch received" : "patch DROPPED (fetch it by id)", t.dropped_patches);
    } else if (kind == "error") {
      ++t.errors;
      std::printf("scan %llu error %s: %s\n", static_cast<unsigned long long>(id),
                  event["code"].get<std::string>().c_str(),
                  event["message"].get<std::string>().c_str());
    } else if (kind == "scan_done") {
      const int stored = event["stored"];
      const int missed_events = std::max(0, stored - t.done);
      std::printf(
          "scan %llu done: %d of %d views stored%s%s; received %d view events and %.1f MB of "
          "patches, dropped %d patches and %d view events\n",
          static_cast<unsigned long long>(id), stored, event["views"].get<int>(),
          event["cancelled"].get<bool>() ? ", cancelled" : "",
          event["failed"].get<bool>() ? ", failed" : "", t.done, double(t.bytes) / 1e6,
          t.dropped_patches + missed_events, missed_events);
      ++totals.scans;
      totals.views += t.done;
      totals.dropped_patches += t.dropped_patches + missed_events;
      totals.dropped_events += missed_events;
      totals.errors += t.errors;
      tallies.erase(id);
    }
    std::fflush(stdout);
  }
  std::printf("watched %d scans: %d views, dropped %d patches and %d view events, %d errors\n",
              totals.scans, totals.views, totals.dropped_patches, totals.dropped_events,
              totals.errors);
}

}  // namespace

void addWatchCommand(CLI::App& app) {
  auto* command =
      app.add_subcommand("watch", "Follow gridscand's stream: a line per view, with drop counts");
  static DaemonOptions daemon_options;
  static int scans = 0;
  addEndpointOptions(command, daemon_options);
  command->add_option("--scans", scans, "Stop after this many scans have ended (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command->callback([] { watch(daemon_options, scans); });
}

}  // namespace gridscan::cli

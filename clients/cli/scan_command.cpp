// `gridscan scan --views N [--sequence TEXT] [--record]`: one scan through gridscand. It follows
// the scan on the stream's events (a line per view), falls back to asking the status should an
// event be lost (the stream drops what a slow reader misses), and ends with the stored patches'
// ids.
#include <cstdio>
#include <optional>
#include <string>
#include <variant>

#include "clients/cli/commands.h"
#include "clients/cli/daemon_endpoint.h"
#include "clients/client/client.h"

namespace gridscan::cli {
namespace {

// How long to wait for an event before asking the status instead.
constexpr std::chrono::milliseconds kEventWait{1000};

bool finished(const nlohmann::json& status, std::uint64_t scan_id) {
  return status["scan"].is_null() || status["scan"]["id"] != scan_id;
}

int runScan(const DaemonOptions& options, const client::ScanOptions& scan) {
  client::Client daemon = connectTo(options);
  client::Subscriber events(client::streamEndpointFor(daemon.status(), options.endpoint), false,
                            curveKeys(options));
  const std::uint64_t id = daemon.scan(scan);
  std::printf("scan %llu started\n", static_cast<unsigned long long>(id));
  std::fflush(stdout);
  bool failed = false;
  for (;;) {
    const std::optional<client::StreamMessage> message = events.next(kEventWait);
    if (!message) {
      if (finished(daemon.status(), id)) break;
      continue;
    }
    const auto* event = std::get_if<nlohmann::json>(&*message);
    if (!event || (*event)["scan_id"] != id) continue;
    const std::string kind = (*event)["event"];
    if (kind == "view_done") {
      std::printf(
          "  view %d: patch %llu, %llu points, capture %.0f ms, decode %.0f ms, "
          "store %.0f ms\n",
          (*event)["view"].get<int>(), (*event)["patch_id"].get<unsigned long long>(),
          (*event)["valid_count"].get<unsigned long long>(), (*event)["capture_ms"].get<double>(),
          (*event)["decode_ms"].get<double>(), (*event)["store_ms"].get<double>());
    } else if (kind == "error") {
      failed = true;
      std::fprintf(stderr, "gridscan: scan %llu: %s\n", static_cast<unsigned long long>(id),
                   (*event)["message"].get<std::string>().c_str());
    } else if (kind == "scan_done") {
      break;
    }
    std::fflush(stdout);
  }
  std::string ids;
  for (const nlohmann::json& p : daemon.list(id))
    ids += (ids.empty() ? "" : " ") + std::to_string(p["id"].get<unsigned long long>());
  std::printf("scan %llu done: patches %s\n", static_cast<unsigned long long>(id),
              ids.empty() ? "(none)" : ids.c_str());
  return failed ? 1 : 0;
}

}  // namespace

void addScanCommand(CLI::App& app) {
  auto* command = app.add_subcommand("scan", "Run a scan through gridscand and wait for it");
  static DaemonOptions daemon_options;
  static client::ScanOptions scan;
  addEndpointOptions(command, daemon_options);
  command->add_option("--views", scan.views, "Views (turntable positions); default: the daemon's");
  command->add_option("--exposure", scan.exposure_us, "Camera exposure, us; default: the daemon's");
  command->add_option("--sequence", scan.sequence,
                      "Pattern sequence text for this scan, e.g. \"nt:steps=5;gamma=2.2\"; "
                      "default: the daemon's (gridscan devices --daemon shows it)");
  command->add_flag("--record", scan.record,
                    "Keep each view's frame set in the daemon's store too (gridscan pull --frames "
                    "fetches it)");
  command->callback([] {
    if (const int status = runScan(daemon_options, scan); status != 0)
      throw CLI::RuntimeError(status);
  });
}

}  // namespace gridscan::cli

// `gridscan status`: what the daemon is doing, its store and its endpoints, in words (or as the
// protocol's JSON with --json).
#include <cstdio>
#include <string>

#include "clients/cli/commands.h"
#include "clients/cli/daemon_endpoint.h"
#include "clients/client/client.h"

namespace gridscan::cli {
namespace {

// What a scan runs beyond its views: its sequence when it is not the config's, and recording.
std::string scanKind(const nlohmann::json& scan, const nlohmann::json& devices) {
  std::string kind;
  if (scan["sequence"] != devices["pattern"])
    kind += ", sequence " + scan["sequence"].get<std::string>();
  if (scan["record"].get<bool>()) kind += ", recording frames";
  return kind;
}

void printStatus(const nlohmann::json& s, const nlohmann::json& devices) {
  std::printf("gridscand: %s\n", s["state"].get<std::string>().c_str());
  if (!s["scan"].is_null()) {
    const auto& scan = s["scan"];
    std::printf("  scan         %llu: %d of %d views captured, %d stored%s%s\n",
                scan["id"].get<unsigned long long>(), scan["captured"].get<int>(),
                scan["views"].get<int>(), scan["stored"].get<int>(),
                scanKind(scan, devices).c_str(),
                scan["cancelled"].get<bool>() ? ", cancelling" : "");
  }
  if (!s["last_scan"].is_null()) {
    const auto& scan = s["last_scan"];
    std::printf("  last scan    %llu: %d of %d views stored%s%s%s\n",
                scan["id"].get<unsigned long long>(), scan["stored"].get<int>(),
                scan["views"].get<int>(), scanKind(scan, devices).c_str(),
                scan["cancelled"].get<bool>() ? ", cancelled" : "",
                scan["failed"].get<bool>() ? ", failed" : "");
  }
  const auto& store = s["store"];
  std::printf("  store        %llu patches, %llu bytes (bounds %llu patches, %llu bytes) in %s\n",
              store["patches"].get<unsigned long long>(), store["bytes"].get<unsigned long long>(),
              store["max_patches"].get<unsigned long long>(),
              store["max_bytes"].get<unsigned long long>(),
              store["directory"].get<std::string>().c_str());
  std::printf(
      "  devices      camera %s (%dx%d %s, %g us), projector %s, stage %s\n",
      devices["camera"]["uri"].get<std::string>().c_str(), devices["camera"]["width"].get<int>(),
      devices["camera"]["height"].get<int>(),
      devices["camera"]["pixel_format"].get<std::string>().c_str(),
      devices["camera"]["exposure_us"].get<double>(),
      devices["projector"]["uri"].get<std::string>().c_str(),
      devices["stage"].is_null() ? "none" : devices["stage"]["uri"].get<std::string>().c_str());
  std::printf("  pattern      %s (%d frames a view)\n",
              devices["pattern"].get<std::string>().c_str(), devices["patterns"].get<int>());
  std::printf("  scans        %llu, errors %llu%s%s\n", s["scans"].get<unsigned long long>(),
              s["errors"].get<unsigned long long>(),
              s["last_error"].get<std::string>().empty() ? "" : ", last: ",
              s["last_error"].get<std::string>().c_str());
  std::string control, stream;
  for (const auto& e : s["endpoints"]["control"]) control += " " + e.get<std::string>();
  for (const auto& e : s["endpoints"]["stream"]) stream += " " + e.get<std::string>();
  std::printf("  control     %s\n  stream      %s\n", control.c_str(), stream.c_str());
}

}  // namespace

void addStatusCommand(CLI::App& app) {
  auto* command = app.add_subcommand("status", "Ask gridscand what it is doing");
  static DaemonOptions daemon_options;
  static bool as_json = false;
  addEndpointOptions(command, daemon_options);
  command->add_flag("--json", as_json, "Print the protocol's status and devices replies");
  command->callback([] {
    client::Client daemon = connectTo(daemon_options);
    const nlohmann::json status = daemon.status();
    const nlohmann::json devices = daemon.devices();
    if (as_json)
      std::printf("%s\n", nlohmann::json{{"status", status}, {"devices", devices}}.dump(2).c_str());
    else
      printStatus(status, devices);
  });
}

}  // namespace gridscan::cli

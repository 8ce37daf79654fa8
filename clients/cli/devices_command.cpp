// `gridscan devices`: the cameras every backend built into this program finds attached, as a table
// or as JSON (docs/cli.md gives the shape), and the projector backends by name. A backend that
// fails to look is reported on stderr and in the exit status, without hiding what the others found.
// With --daemon it asks a running gridscand instead which devices it has open.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clients/cli/commands.h"
#include "clients/cli/daemon_endpoint.h"
#include "clients/client/client.h"
#include "drivers/device_context.h"
#include "drivers/factory.h"
#include "pipeline/core/error.h"
#ifdef GRIDSCAN_WITH_SIMULATOR
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/virtual_rig/virtual_rig.h"
#endif

namespace gridscan::cli {
namespace {

struct DevicesOptions {
  bool json = false;
  bool sim = false;
  bool daemon = false;
  DaemonOptions endpoint;
};

std::string joined(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
  return out.empty() ? "none" : out;
}

std::string sensorText(const drivers::SensorSize& sensor) {
  return std::to_string(sensor.width) + "x" + std::to_string(sensor.height);
}

nlohmann::ordered_json listingJson(const drivers::CameraListing& listing) {
  nlohmann::ordered_json cameras = nlohmann::ordered_json::array();
  for (const drivers::CameraInfo& c : listing.cameras)
    cameras.push_back({{"uri", c.uri},
                       {"model", c.model},
                       {"serial", c.serial},
                       {"pixel_formats", c.pixel_formats},
                       {"sensor", {{"width", c.sensor.width}, {"height", c.sensor.height}}}});
  return {{"cameras", cameras},
          {"problems", listing.problems},
          {"camera_backends", drivers::cameraBackends()},
          {"projector_backends", drivers::projectorBackends()}};
}

void printTable(const drivers::CameraListing& listing) {
  const std::vector<std::string> backends = drivers::cameraBackends();
  if (listing.cameras.empty()) {
    std::printf("no cameras found; camera backends built: %s\n", joined(backends, ", ").c_str());
  } else {
    std::vector<std::vector<std::string>> rows{{"URI", "MODEL", "SERIAL", "SENSOR", "FORMATS"}};
    for (const drivers::CameraInfo& c : listing.cameras)
      rows.push_back(
          {c.uri, c.model, c.serial, sensorText(c.sensor), joined(c.pixel_formats, ",")});
    std::vector<std::size_t> widths(rows.front().size(), 0);
    for (const auto& row : rows)
      for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
    for (const auto& row : rows) {
      std::string line;
      for (std::size_t i = 0; i < row.size(); ++i) {
        line += row[i];
        if (i + 1 < row.size()) line += std::string(widths[i] - row[i].size() + 2, ' ');
      }
      std::printf("%s\n", line.c_str());
    }
    std::printf("camera backends built: %s\n", joined(backends, ", ").c_str());
  }
  std::printf("projector backends built: %s (projectors are not listed yet)\n",
              joined(drivers::projectorBackends(), ", ").c_str());
}

// The devices reply of gridscand (docs/protocol.md), in words.
void printDaemonDevices(const nlohmann::json& d, const std::string& endpoint) {
  const nlohmann::json& c = d["camera"];
  std::printf("gridscand at %s has open:\n", endpoint.c_str());
  std::printf("  camera       %s: %dx%d %s, exposure %g us, trigger %s\n",
              c["uri"].get<std::string>().c_str(), c["width"].get<int>(), c["height"].get<int>(),
              c["pixel_format"].get<std::string>().c_str(), c["exposure_us"].get<double>(),
              c["trigger_mode"].get<std::string>().c_str());
  const nlohmann::json& p = d["projector"];
  std::printf("  projector    %s: %dx%d\n", p["uri"].get<std::string>().c_str(),
              p["width"].get<int>(), p["height"].get<int>());
  if (d["stage"].is_null())
    std::printf("  stage        none (a scan is one view)\n");
  else
    std::printf("  stage        %s at %g deg\n", d["stage"]["uri"].get<std::string>().c_str(),
                d["stage"]["position_deg"].get<double>());
  std::printf("  calibration  %s\n", d["calibration"].get<std::string>().c_str());
  std::printf("  pattern      %s (%d frames a view)\n", d["pattern"].get<std::string>().c_str(),
              d["patterns"].get<int>());
}

int runDevices(const DevicesOptions& o) {
  if (o.daemon && o.sim)
    throw Error(
        "devices: --sim lists this program's own simulated camera, not the daemon's: "
        "leave it out with --daemon");
  if (o.daemon) {
    client::Client daemon = connectTo(o.endpoint);
    const nlohmann::json devices = daemon.devices();
    if (o.json)
      std::printf("%s\n", devices.dump(2).c_str());
    else
      printDaemonDevices(devices, o.endpoint.endpoint);
    return 0;
  }
  drivers::DeviceContext context;
#ifdef GRIDSCAN_WITH_SIMULATOR
  // The in-process camera is attached only to a virtual rig; the scene does not matter for
  // listing, and a virtual rig casts no ray until it is imaged.
  std::unique_ptr<sim::VirtualRig> rig;
  if (o.sim) {
    rig = std::make_unique<sim::VirtualRig>(sim::RigSpec{}, sim::namedScene("plane"));
    context.virtual_rig = rig.get();
  }
#endif
  const drivers::CameraListing listing = drivers::listCameras(context);
  if (o.json)
    std::printf("%s\n", listingJson(listing).dump(2).c_str());
  else
    printTable(listing);
  for (const std::string& problem : listing.problems)
    std::fprintf(stderr, "gridscan devices: %s\n", problem.c_str());
  return listing.problems.empty() ? 0 : 1;
}

}  // namespace

void addDevicesCommand(CLI::App& app) {
  auto* devices = app.add_subcommand(
      "devices", "List the attached cameras of every backend built in, and the projector backends");
  static DevicesOptions options;
  devices->add_flag("--json", options.json, "Print the listing as JSON (docs/cli.md)");
#ifdef GRIDSCAN_WITH_SIMULATOR
  devices->add_flag("--sim", options.sim,
                    "Also list the in-process simulated camera, on the default rig");
#endif
  devices->add_flag("--daemon", options.daemon,
                    "Ask a running gridscand which devices it has open, instead of listing");
  addEndpointOptions(devices, options.endpoint);
  // A listing with problems is still printed in full; the exit status says it is partial.
  devices->callback([] {
    const int status = runDevices(options);
    if (status != 0) throw CLI::RuntimeError(status);
  });
}

}  // namespace gridscan::cli

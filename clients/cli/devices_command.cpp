// `gridscan devices`: the cameras every backend built into this program finds attached, as a table
// or as JSON (docs/cli.md gives the shape), and the projector backends by name. A backend that
// fails to look is reported on stderr and in the exit status, without hiding what the others found.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clients/cli/commands.h"
#include "drivers/device_context.h"
#include "drivers/factory.h"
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

int runDevices(const DevicesOptions& o) {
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
  // A listing with problems is still printed in full; the exit status says it is partial.
  devices->callback([] {
    const int status = runDevices(options);
    if (status != 0) throw CLI::RuntimeError(status);
  });
}

}  // namespace gridscan::cli

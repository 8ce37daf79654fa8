// `gridscan devices`, run as a program, against a gridscan-simcam on loopback: the Aravis backend
// lists it with its model, serial, pixel formats and sensor, in JSON and in the table; listing
// leaves the device as it was; with no simcam there is no Aravis camera; and a device that cannot
// be opened is reported as the Aravis backend's problem. Every test holds
// 127.0.0.1's GigE lock (tests/support/simcam_process.h), so no other test's device answers.
#include <arv.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/camera/aravis/glib_handles.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/simcam_process.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

using drivers::GErrorSink;
using drivers::GObjectPtr;
using testing::runGridscan;
using testing::RunResult;
using testing::SimcamProcess;
using testing::SimcamSetup;

const std::string kUri = std::string("aravis:") + SimcamProcess::kAddress;

const std::string kCameraBackends = GRIDSCAN_CLI_CAMERA_BACKENDS;

SimcamSetup listedSimcam() {
  SimcamSetup setup;
  setup.serial = "LISTME7";
  setup.sensor = "320x256";
  return setup;
}

std::vector<nlohmann::json> aravisCameras(const nlohmann::json& listing) {
  std::vector<nlohmann::json> out;
  for (const nlohmann::json& c : listing.at("cameras"))
    if (c.at("uri").get<std::string>().rfind("aravis:", 0) == 0) out.push_back(c);
  return out;
}

TEST(DevicesGige, ListsTheSimcamWithItsModelSerialFormatsAndSensor) {
  const SimcamProcess simcam(listedSimcam());
  const RunResult run = runGridscan({"devices", "--json"}, testing::freshTestDir());
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  EXPECT_EQ(run.err, "");
  const nlohmann::json listing = nlohmann::json::parse(run.out);
  EXPECT_EQ(listing.at("problems"), nlohmann::json::array());
  const std::vector<nlohmann::json> cameras = aravisCameras(listing);
  ASSERT_EQ(cameras.size(), 1u) << run.out;
  const nlohmann::json& c = cameras.front();
  EXPECT_EQ(c.at("uri"), kUri);
  EXPECT_EQ(c.at("model"), "simcam");
  EXPECT_EQ(c.at("serial"), "LISTME7");
  EXPECT_EQ(c.at("pixel_formats"), nlohmann::json({"Mono8", "Mono12", "Mono16"}));
  EXPECT_EQ(c.at("sensor"), nlohmann::json({{"width", 320}, {"height", 256}}));
  EXPECT_EQ(listing.at("camera_backends"), nlohmann::json(testing::splitList(kCameraBackends)));
}

TEST(DevicesGige, TheTableSaysTheSame) {
  const SimcamProcess simcam(listedSimcam());
  const RunResult run = runGridscan({"devices"}, testing::freshTestDir());
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  const std::string row = testing::lineStartingWith(run.out, kUri + " ");
  ASSERT_NE(row, "") << run.out;
  EXPECT_CONTAINS(row, " simcam ");
  EXPECT_CONTAINS(row, " LISTME7 ");
  EXPECT_CONTAINS(row, " 320x256 ");
  EXPECT_CONTAINS(row, " Mono8,Mono12,Mono16");
  EXPECT_CONTAINS(run.out, "camera backends built: " + kCameraBackends + "\n");
}

std::string text(const char* value) {
  return value ? value : "(none)";
}

// What the device is set to, read straight through Aravis.
struct DeviceState {
  std::string pixel_format;
  std::string trigger_mode;
  gint width = 0;
  bool operator==(const DeviceState&) const = default;
};

DeviceState readState() {
  GErrorSink err;
  GObjectPtr<ArvCamera> camera(arv_camera_new(SimcamProcess::kAddress, err.out()));
  err.check(kUri, "opening");
  DeviceState state;
  state.pixel_format = text(arv_camera_get_pixel_format_as_string(camera.get(), err.out()));
  err.check(kUri, "reading PixelFormat");
  state.trigger_mode = text(arv_camera_get_string(camera.get(), "TriggerMode", err.out()));
  err.check(kUri, "reading TriggerMode");
  state.width = arv_camera_get_integer(camera.get(), "Width", err.out());
  err.check(kUri, "reading Width");
  return state;
}

// Listing only looks: a device set up by another program (here free-running, 160 wide, Mono16)
// is still so afterwards; opening it as a gridscan camera would have reset all three.
TEST(DevicesGige, ListingLeavesTheDeviceAsItWas) {
  const SimcamProcess simcam(listedSimcam());
  {
    GErrorSink err;
    GObjectPtr<ArvCamera> camera(arv_camera_new(SimcamProcess::kAddress, err.out()));
    err.check(kUri, "opening");
    arv_camera_clear_triggers(camera.get(), err.out());
    err.check(kUri, "clearing triggers");
    arv_camera_set_pixel_format_from_string(camera.get(), "Mono16", err.out());
    err.check(kUri, "setting PixelFormat");
    arv_camera_set_integer(camera.get(), "Width", 160, err.out());
    err.check(kUri, "setting Width");
  }
  const DeviceState before = readState();
  ASSERT_EQ(before, (DeviceState{"Mono16", "Off", 160}));
  const RunResult run = runGridscan({"devices"}, testing::freshTestDir());
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  EXPECT_CONTAINS(run.out, kUri);
  EXPECT_EQ(readState(), before);
}

TEST(DevicesGige, WithoutASimcamNoAravisCameraIsListed) {
  const testing::AddressLock lock(SimcamProcess::kAddress);
  const std::filesystem::path dir = testing::freshTestDir();
  const RunResult json = runGridscan({"devices", "--json"}, dir / "json");
  ASSERT_EQ(json.status, 0) << json.out << json.err;
  EXPECT_EQ(aravisCameras(nlohmann::json::parse(json.out)), std::vector<nlohmann::json>{})
      << json.out;
  const RunResult table = runGridscan({"devices"}, dir / "table");
  EXPECT_EQ(table.status, 0) << table.err;
  EXPECT_EQ(
      table.out.rfind("no cameras found; camera backends built: " + kCameraBackends + "\n", 0), 0u)
      << table.out;
}

// A device that answers discovery but cannot be opened: Aravis's own fake camera, serving a broken
// GenICam description (as a camera with a corrupt one would). The Aravis backend then cannot look;
// that is one problem, on stderr, in the JSON and in the exit status, and the other backends'
// cameras are still listed.
TEST(DevicesGige, ABackendThatCannotLookIsAProblemAndHidesNoOther) {
  const testing::AddressLock lock(SimcamProcess::kAddress);
  const std::filesystem::path dir = testing::freshTestDir();
  std::ofstream(dir / "broken.xml") << "<?xml version=\"1.0\"?>\n<NoGenICam/>\n";
  const GObjectPtr<ArvGvFakeCamera> device(arv_gv_fake_camera_new_full(
      SimcamProcess::kAddress, "BROKEN1", (dir / "broken.xml").c_str()));
  ASSERT_TRUE(device && arv_gv_fake_camera_is_running(device.get()));

  const RunResult run = runGridscan({"devices", "--json", "--sim"}, dir / "log");
  EXPECT_EQ(run.status, 1) << run.out << run.err;
  const nlohmann::json listing = nlohmann::json::parse(run.out);
  ASSERT_EQ(listing.at("problems").size(), 1u) << run.out;
  const std::string problem = listing.at("problems").at(0);
  EXPECT_EQ(problem.rfind("backend 'aravis': " + kUri + ": ", 0), 0u) << problem;
  // Aravis itself logs its parser's complaints on stderr too.
  EXPECT_EQ(testing::lineStartingWith(run.err, "gridscan devices: "),
            "gridscan devices: " + problem)
      << run.err;
  EXPECT_EQ(aravisCameras(listing), std::vector<nlohmann::json>{}) << run.out;
  ASSERT_EQ(listing.at("cameras").size(), 1u) << run.out;
  EXPECT_EQ(listing.at("cameras").at(0).at("uri"), "sim");
}

}  // namespace
}  // namespace gridscan

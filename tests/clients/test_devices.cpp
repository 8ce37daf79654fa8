// `gridscan devices`, run as a program, on what needs no device: the in-process simulated camera
// that --sim attaches, as JSON and as a table, and the backends it names. The Aravis side, with a
// gridscan-simcam on loopback, is in clients/gige.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

using testing::runGridscan;
using testing::RunResult;

// The listed camera of `uri`, or null.
const nlohmann::json* camera(const nlohmann::json& listing, const std::string& uri) {
  for (const nlohmann::json& c : listing.at("cameras"))
    if (c.at("uri") == uri) return &c;
  return nullptr;
}

bool contains(const nlohmann::json& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

TEST(Devices, SimListsTheSimulatedCameraOfTheDefaultRig) {
  const RunResult run = runGridscan({"devices", "--sim", "--json"}, testing::freshTestDir());
  const nlohmann::json listing = nlohmann::json::parse(run.out);
  // Another test's simcam may be on loopback now; whatever Aravis finds, the status says whether
  // every backend looked.
  EXPECT_EQ(run.status, listing.at("problems").empty() ? 0 : 1) << run.err;
  const nlohmann::json* sim = camera(listing, "sim");
  ASSERT_NE(sim, nullptr) << run.out;
  EXPECT_EQ(sim->at("model"), "gridscan simulated camera");
  EXPECT_EQ(sim->at("serial"), "sim");
  EXPECT_EQ(sim->at("pixel_formats"), nlohmann::json({"Mono8", "Mono12", "Mono16"}));
  EXPECT_EQ(sim->at("sensor"), nlohmann::json({{"width", 1280}, {"height", 1024}}));
  EXPECT_TRUE(contains(listing.at("camera_backends"), "sim")) << run.out;
  EXPECT_EQ(listing.at("camera_backends"),
            nlohmann::json(testing::splitList(GRIDSCAN_CLI_CAMERA_BACKENDS)));
  EXPECT_EQ(listing.at("projector_backends"),
            nlohmann::json(testing::splitList(GRIDSCAN_CLI_PROJECTOR_BACKENDS)));
}

TEST(Devices, WithoutSimThereIsNoSimulatedCamera) {
  const RunResult run = runGridscan({"devices", "--json"}, testing::freshTestDir());
  const nlohmann::json listing = nlohmann::json::parse(run.out);
  EXPECT_EQ(camera(listing, "sim"), nullptr) << run.out;
  EXPECT_TRUE(contains(listing.at("camera_backends"), "sim")) << run.out;
}

TEST(Devices, TheTableSaysWhatTheJsonSays) {
  const RunResult run = runGridscan({"devices", "--sim"}, testing::freshTestDir());
  ASSERT_NE(run.out.find("URI"), std::string::npos) << run.out;
  const std::string row = testing::lineStartingWith(run.out, "sim ");
  EXPECT_CONTAINS(row, "gridscan simulated camera");
  EXPECT_CONTAINS(row, "1280x1024");
  EXPECT_CONTAINS(row, "Mono8,Mono12,Mono16");
  EXPECT_CONTAINS(run.out,
                  std::string("camera backends built: ") + GRIDSCAN_CLI_CAMERA_BACKENDS + "\n");
  EXPECT_CONTAINS(run.out, std::string("projector backends built: ") +
                               GRIDSCAN_CLI_PROJECTOR_BACKENDS +
                               " (projectors are not listed yet)");
}

TEST(Devices, AnUnknownOptionIsAUsageError) {
  const RunResult run = runGridscan({"devices", "--everything"}, testing::freshTestDir());
  EXPECT_NE(run.status, 0);
  EXPECT_CONTAINS(run.err, "--everything");
}

}  // namespace
}  // namespace gridscan

// gridscand's config: the embedded default is the simulated rig with resolved directories and
// loopback endpoints; a file changes only the keys it names; every kind of bad input is an error
// naming the file, the line and the key.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "daemon/config/daemon_config.h"
#include "daemon/config/endpoint.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan::daemon {
namespace {

using gridscan::testing::errorOf;

TEST(DaemonConfig, TheDefaultIsTheSimulatedRigOnLoopback) {
  ::setenv("STATE_DIRECTORY", "/var/lib/gridscan-test:/other", 1);
  ::setenv("RUNTIME_DIRECTORY", "/run/gridscan-test", 1);
  const DaemonConfig c = defaultConfig();
  ::unsetenv("STATE_DIRECTORY");
  ::unsetenv("RUNTIME_DIRECTORY");
  EXPECT_EQ(c.source, "<embedded default>");
  EXPECT_EQ(c.devices.camera, "sim");
  EXPECT_EQ(c.devices.projector, "sim");
  EXPECT_EQ(c.devices.stage, "sim");
  EXPECT_EQ(c.devices.calibration, "");
  EXPECT_EQ(c.simulation.scene, "part");
  EXPECT_EQ(c.simulation.sensor_width, 1280);
  EXPECT_EQ(c.simulation.sensor_height, 1024);
  EXPECT_EQ(c.scan.views, 1);
  EXPECT_EQ(c.store.directory, "/var/lib/gridscan-test");
  EXPECT_EQ(c.server.runtime_directory, "/run/gridscan-test");
  EXPECT_EQ(c.server.control,
            (std::vector<std::string>{"tcp://127.0.0.1:5560", "ipc:///run/gridscan-test/control"}));
  EXPECT_EQ(c.server.stream,
            (std::vector<std::string>{"tcp://127.0.0.1:5561", "ipc:///run/gridscan-test/stream"}));
  const nlohmann::json j = nlohmann::json::parse(configJson(c));
  EXPECT_EQ(j["scan"]["pattern"], "het:steps=4;periods=20,22,24;gamma=2.2");
  EXPECT_EQ(j["store"]["max_bytes"], 1073741824);
}

TEST(DaemonConfig, AFileChangesOnlyTheKeysItNames) {
  const DaemonConfig c = parseConfig(
      "[scan]\nviews = 8\nexposure_us = 2500.5\n[store]\ndirectory = \"/tmp/spool\"\n"
      "[server]\ncontrol = [\"ipc:///tmp/c\"]\n",
      "rig.toml");
  EXPECT_EQ(c.source, "rig.toml");
  EXPECT_EQ(c.scan.views, 8);
  EXPECT_EQ(c.scan.exposure_us, 2500.5);
  EXPECT_EQ(c.scan.frame_timeout_ms, 2000);
  EXPECT_EQ(c.store.directory, "/tmp/spool");
  EXPECT_EQ(c.server.control, std::vector<std::string>{"ipc:///tmp/c"});
  EXPECT_EQ(c.server.stream.size(), 2u) << "stream keeps its default";
  EXPECT_EQ(c.devices.camera, "sim");
}

TEST(DaemonConfig, BadInputNamesTheFileTheLineAndTheKey) {
  auto error = [](const std::string& text) {
    return errorOf([&] { parseConfig(text, "rig.toml"); });
  };
  EXPECT_EQ(error("[scan]\nviews = 8\nview = 2\n"),
            "rig.toml:3: unknown key 'scan.view' (the [scan] keys are: pattern, views, "
            "exposure_us, frame_timeout_ms, decode_threads)");
  EXPECT_EQ(error("[scan]\n[scn]\nviews = 2\n"),
            "rig.toml:2: unknown table [scn] (the tables are: devices, simulation, scan, store, "
            "server)");
  EXPECT_EQ(error("[scan]\n\nviews = \"eight\"\n"),
            "rig.toml:3: scan.views: must be an integer, not a string");
  EXPECT_EQ(error("[scan]\nviews = 0\n"), "rig.toml:2: scan.views: 0 is out of range (1..360)");
  EXPECT_EQ(error("[store]\nmax_bytes = 1000\n"),
            "rig.toml:2: store.max_bytes: 1000 is out of range (1048576..1099511627776)");
  EXPECT_EQ(error("[simulation]\nsensor = [320]\n"),
            "rig.toml:2: simulation.sensor: must be an array of two integers, [width, height]");
  EXPECT_EQ(error("[simulation]\nsensor = [320, 8]\n"),
            "rig.toml:2: simulation.sensor[1]: 8 is out of range (16..8192)");
  EXPECT_EQ(error("[server]\ncontrol = [\"ipc:///tmp/c\", 5]\n"),
            "rig.toml:2: server.control[1]: must be a string, not an integer");
  EXPECT_EQ(error("devices = 3\n"), "rig.toml:1: devices: must be a table, not an integer");
  EXPECT_EQ(error("[scan]\nexposure_us = 0.5\n"),
            "rig.toml:2: scan.exposure_us: 0.5 is out of range (1..1e+07)");
  EXPECT_TRUE(
      error("[scan]\npattern = \"het:steps=2\"\n").starts_with("rig.toml:2: scan.pattern: "))
      << error("[scan]\npattern = \"het:steps=2\"\n");
  EXPECT_EQ(error("[scan]\nviews = 1\n[scan\n"),
            "rig.toml:3: not valid TOML: toml::parse_key: an invalid key appeared.");
}

TEST(DaemonConfig, OnlyLoopbackAndIpcEndpointsAreServed) {
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://127.0.0.1:5560", "e"); }), "no error");
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://[::1]:*", "e"); }), "no error");
  EXPECT_EQ(errorOf([] { checkEndpoint("ipc:///run/gridscan/control", "e"); }), "no error");
  EXPECT_EQ(errorOf([] { parseConfig("[server]\nstream = [\"tcp://0.0.0.0:5561\"]\n", "r"); }),
            "r:2: server.stream[0]: 'tcp://0.0.0.0:5561': '0.0.0.0' is not a loopback address; "
            "serving another interface needs ZeroMQ CURVE keys, which this gridscand does not "
            "serve yet (use 127.0.0.1, [::1] or ipc://)");
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://192.168.1.2:5560", "e"); }).substr(0, 40),
            "e: 'tcp://192.168.1.2:5560': '192.168.1.");
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://127.0.0.1", "e"); }),
            "e: 'tcp://127.0.0.1': needs a port (tcp://127.0.0.1:<port>, or * for any free one)");
  EXPECT_EQ(errorOf([] { checkEndpoint("inproc://x", "e"); }),
            "e: 'inproc://x': not a tcp:// or ipc:// endpoint");
}

TEST(DaemonConfig, AFileIsReadFromDiskAndAMissingOneIsNamed) {
  const auto dir = gridscan::testing::freshTestDir();
  std::ofstream(dir / "g.toml") << "[scan]\nviews = 4\n";
  EXPECT_EQ(loadConfig(dir / "g.toml").scan.views, 4);
  EXPECT_EQ(loadConfig(dir / "g.toml").source, (dir / "g.toml").string());
  EXPECT_NE(errorOf([&] { loadConfig(dir / "none.toml"); }).find((dir / "none.toml").string()),
            std::string::npos);
}

}  // namespace
}  // namespace gridscan::daemon

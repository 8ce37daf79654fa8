// gridscand's config: the embedded default is the simulated rig with resolved directories and
// loopback endpoints; a file changes only the keys it names; every kind of bad input is an error
// naming the file, the line and the key.
#include <gtest/gtest.h>

#include <zmq.h>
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
  EXPECT_EQ(c.store.zstd_level, 1);
  EXPECT_EQ(j["store"]["zstd_level"], 1);
}

TEST(DaemonConfig, TheStoresZstdLevelIsOneToNineteen) {
  EXPECT_EQ(parseConfig("[store]\nzstd_level = 19\n", "rig.toml").store.zstd_level, 19);
  EXPECT_EQ(parseConfig("[store]\nzstd_level = 3\n", "rig.toml").store.zstd_level, 3);
  const auto error = [](const std::string& text) {
    return errorOf([&] { parseConfig(text, "rig.toml"); });
  };
  EXPECT_EQ(error("[store]\nmax_patches = 10\nzstd_level = 0\n"),
            "rig.toml:3: store.zstd_level: 0 is out of range (1..19)");
  EXPECT_EQ(error("[store]\nzstd_level = 20\n"),
            "rig.toml:2: store.zstd_level: 20 is out of range (1..19)");
  EXPECT_EQ(error("[store]\nzstd_level = 1.5\n"),
            "rig.toml:2: store.zstd_level: must be an integer, not a float");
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

TEST(DaemonConfig, WithoutCurveKeysOnlyLoopbackAndIpcEndpointsAreServed) {
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://127.0.0.1:5560", "e", false); }), "no error");
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://[::1]:*", "e", false); }), "no error");
  EXPECT_EQ(errorOf([] { checkEndpoint("ipc:///run/gridscan/control", "e", false); }), "no error");
  EXPECT_EQ(errorOf([] { parseConfig("[server]\nstream = [\"tcp://0.0.0.0:5561\"]\n", "r"); }),
            "r:2: server.stream[0]: 'tcp://0.0.0.0:5561': '0.0.0.0' is not a loopback address; "
            "serving another interface needs ZeroMQ CURVE keys: set server.curve_secret_key and "
            "server.curve_client_keys (docs/config.md), or use 127.0.0.1, [::1] or ipc://");
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://192.168.1.2:5560", "e", false); }).substr(0, 40),
            "e: 'tcp://192.168.1.2:5560': '192.168.1.");
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://192.168.1.2:5560", "e", true); }), "no error");
  EXPECT_EQ(errorOf([] { checkEndpoint("tcp://127.0.0.1", "e", true); }),
            "e: 'tcp://127.0.0.1': needs a port (tcp://127.0.0.1:<port>, or * for any free one)");
  EXPECT_EQ(errorOf([] { checkEndpoint("inproc://x", "e", true); }),
            "e: 'inproc://x': not a tcp:// or ipc:// endpoint");
}

// A key pair as zmq_curve_keypair makes it, Z85.
std::pair<std::string, std::string> keyPair() {
  char public_key[41], secret_key[41];
  if (zmq_curve_keypair(public_key, secret_key) != 0) throw std::runtime_error("no CURVE");
  return {public_key, secret_key};
}

TEST(DaemonConfig, CurveKeysAreReadFromTheirFilesAndAdmitAnotherInterface) {
  const auto dir = gridscan::testing::freshTestDir();
  const auto [server_public, server_secret] = keyPair();
  const auto [alice, alice_secret] = keyPair();
  const auto [bob, bob_secret] = keyPair();
  std::ofstream(dir / "server.key") << server_secret << "\n";
  std::ofstream(dir / "clients.keys") << "# the rig's clients\n"
                                      << alice << "\n\n  " << bob << "\n";
  const DaemonConfig c =
      parseConfig("[server]\ncurve_secret_key = \"" + (dir / "server.key").string() +
                      "\"\ncurve_client_keys = \"" + (dir / "clients.keys").string() +
                      "\"\ncontrol = [\"tcp://0.0.0.0:5560\"]\n",
                  "r");
  EXPECT_TRUE(c.server.curve.enabled());
  EXPECT_EQ(c.server.curve.secret_key, server_secret);
  EXPECT_EQ(c.server.curve.client_keys, (std::vector<std::string>{alice, bob}));
  EXPECT_EQ(c.server.control, std::vector<std::string>{"tcp://0.0.0.0:5560"});
  const nlohmann::json j = nlohmann::json::parse(configJson(c));
  EXPECT_EQ(j["server"]["curve_secret_key"], (dir / "server.key").string());  // the path only
  EXPECT_EQ(configJson(c).find(server_secret), std::string::npos);
  EXPECT_FALSE(defaultConfig().server.curve.enabled());
}

TEST(DaemonConfig, ABadCurveKeyFileIsAnErrorNamingTheKeyAndTheFileLine) {
  const auto dir = gridscan::testing::freshTestDir();
  const auto [server_public, server_secret] = keyPair();
  const auto [alice, alice_secret] = keyPair();
  std::ofstream(dir / "server.key") << server_secret << "\n";
  std::ofstream(dir / "two.key") << server_secret << "\n" << alice_secret << "\n";
  std::ofstream(dir / "clients.keys") << alice << "\n";
  std::ofstream(dir / "bad.keys") << alice << "\n" << alice.substr(0, 39) << "\n";
  std::ofstream(dir / "notz85.keys") << std::string(40, '"') << "\n";
  std::ofstream(dir / "empty.keys") << "# nobody\n";
  const std::string secret = (dir / "server.key").string(),
                    clients = (dir / "clients.keys").string();
  const auto error = [](const std::string& secret_key, const std::string& client_keys) {
    return errorOf([&] {
      parseConfig("[server]\ncurve_secret_key = \"" + secret_key + "\"\ncurve_client_keys = \"" +
                      client_keys + "\"\n",
                  "r");
    });
  };
  EXPECT_EQ(error(secret, clients), "no error");
  EXPECT_EQ(error(secret, (dir / "bad.keys").string()),
            "r:3: server.curve_client_keys: " + (dir / "bad.keys").string() +
                ":2: not a CURVE key (40 characters of Z85, as zmq_curve_keypair makes)");
  EXPECT_EQ(error(secret, (dir / "notz85.keys").string()),
            "r:3: server.curve_client_keys: " + (dir / "notz85.keys").string() +
                ":1: not a CURVE key (40 characters of Z85, as zmq_curve_keypair makes)");
  EXPECT_EQ(error(secret, (dir / "empty.keys").string()),
            "r:3: server.curve_client_keys: " + (dir / "empty.keys").string() + ": holds no key");
  EXPECT_EQ(error((dir / "two.key").string(), clients),
            "r:2: server.curve_secret_key: " + (dir / "two.key").string() +
                ": holds 2 keys; a secret key file holds one");
  EXPECT_EQ(error("server.key", clients),
            "r:2: server.curve_secret_key: 'server.key' must be an absolute path");
  EXPECT_TRUE(error((dir / "missing.key").string(), clients)
                  .starts_with("r:2: server.curve_secret_key: " + (dir / "missing.key").string()))
      << error((dir / "missing.key").string(), clients);
  EXPECT_EQ(error(secret, ""),
            "r:2: server.curve_secret_key: needs server.curve_client_keys as well (CURVE needs "
            "the server's secret key and the clients' keys)");
  EXPECT_EQ(error("", clients),
            "r:3: server.curve_client_keys: needs server.curve_secret_key as well (CURVE needs "
            "the server's secret key and the clients' keys)");
}

// server.stream_encoding: auto is raw while every stream endpoint is ipc:// or loopback TCP and
// zstd once one reaches another interface; raw and zstd are taken as they are; it reads resolved.
TEST(DaemonConfig, TheStreamIsRawOnLocalEndpointsUnlessTheConfigSaysOtherwise) {
  EXPECT_EQ(defaultConfig().server.stream_encoding, StreamEncoding::Raw);
  EXPECT_EQ(nlohmann::json::parse(configJson(defaultConfig()))["server"]["stream_encoding"], "raw");
  const auto encoding = [](const std::string& server) {
    return parseConfig("[server]\n" + server, "r").server.stream_encoding;
  };
  EXPECT_EQ(encoding("stream = [\"ipc:///tmp/s\", \"tcp://[::1]:*\", \"tcp://localhost:5561\"]\n"),
            StreamEncoding::Raw);
  EXPECT_EQ(encoding("stream_encoding = \"auto\"\n"), StreamEncoding::Raw);
  EXPECT_EQ(encoding("stream_encoding = \"zstd\"\n"), StreamEncoding::Zstd);
  EXPECT_EQ(nlohmann::json::parse(configJson(parseConfig("[server]\nstream_encoding = \"zstd\"\n",
                                                         "r")))["server"]["stream_encoding"],
            "zstd");
  EXPECT_EQ(streamEncodingFor({"ipc:///tmp/s", "tcp://127.0.0.1:5561"}), StreamEncoding::Raw);
  EXPECT_EQ(streamEncodingFor({"ipc:///tmp/s", "tcp://192.168.1.2:5561"}), StreamEncoding::Zstd);
  EXPECT_EQ(streamEncodingFor({"tcp://0.0.0.0:5561"}), StreamEncoding::Zstd);

  // Another interface, which needs CURVE keys.
  const auto dir = gridscan::testing::freshTestDir();
  const auto [server_public, server_secret] = keyPair();
  const auto [alice, alice_secret] = keyPair();
  std::ofstream(dir / "server.key") << server_secret << "\n";
  std::ofstream(dir / "clients.keys") << alice << "\n";
  const std::string curve = "curve_secret_key = \"" + (dir / "server.key").string() +
                            "\"\ncurve_client_keys = \"" + (dir / "clients.keys").string() +
                            "\"\nstream = [\"ipc:///tmp/s\", \"tcp://0.0.0.0:5561\"]\n";
  EXPECT_EQ(encoding(curve), StreamEncoding::Zstd);
  EXPECT_EQ(encoding(curve + "stream_encoding = \"raw\"\n"), StreamEncoding::Raw);
}

TEST(DaemonConfig, ABadStreamEncodingNamesTheFileTheLineAndTheKey) {
  auto error = [](const std::string& text) {
    return errorOf([&] { parseConfig(text, "rig.toml"); });
  };
  EXPECT_EQ(error("[server]\nstream_encoding = \"lz4\"\n"),
            "rig.toml:2: server.stream_encoding: 'lz4' is not an encoding (auto, raw or zstd)");
  EXPECT_EQ(error("[server]\n\nstream_encoding = \"Raw\"\n"),
            "rig.toml:3: server.stream_encoding: 'Raw' is not an encoding (auto, raw or zstd)");
  EXPECT_EQ(error("[server]\nstream_encoding = \"\"\n"),
            "rig.toml:2: server.stream_encoding: '' is not an encoding (auto, raw or zstd)");
  EXPECT_EQ(error("[server]\nstream_encoding = false\n"),
            "rig.toml:2: server.stream_encoding: must be a string, not a boolean");
  EXPECT_EQ(error("[server]\nstream_encoding = [\"raw\"]\n"),
            "rig.toml:2: server.stream_encoding: must be a string, not an array");
  EXPECT_EQ(error("[stream]\nencoding = \"raw\"\n"),
            "rig.toml:1: unknown table [stream] (the tables are: devices, simulation, scan, store, "
            "server)");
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

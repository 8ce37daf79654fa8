// Bad input to gridscand gets the documented error (docs/protocol.md, docs/config.md) and the
// daemon keeps serving: a bad config, malformed and oversized requests, unknown commands, fields
// and ids, a scan while a scan runs, a cancel with none.
#include <gtest/gtest.h>

#include <fstream>

#include "daemon/server/protocol.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"
#include "tests/support/test_environment.h"

namespace gridscan::testing {
namespace {

using nlohmann::json;

// The error of a raw exchange: {"code", "message"}, or null for a reply that is not an error.
json errorOf(client::Client& daemon, const std::vector<std::string>& frames) {
  const std::vector<std::string> reply = daemon.exchange(frames);
  EXPECT_EQ(reply.size(), 1u);
  const json answer = json::parse(reply.at(0));
  EXPECT_EQ(answer["protocol"], protocol::kVersion);
  return answer.contains("error") ? answer["error"] : json(nullptr);
}

std::string codeOf(client::Client& daemon, const std::string& request) {
  const json error = errorOf(daemon, {request});
  return error.is_null() ? "no error" : error["code"].get<std::string>();
}

TEST(Gridscand, MalformedAndOversizedRequestsGetTheirErrorsAndTheDaemonServesOn) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "max_request_bytes = 1024\n");  // appended to the config's [server]
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());

  EXPECT_EQ(codeOf(client, "{not json"), "malformed");
  EXPECT_EQ(codeOf(client, "[1, 2]"), "malformed");
  EXPECT_EQ(codeOf(client, ""), "malformed");
  EXPECT_EQ(errorOf(client, {"{\"protocol\":1,\"command\":\"status\"}", "extra"})["code"],
            "malformed");
  EXPECT_EQ(codeOf(client, R"({"command":"status"})"), "version");
  EXPECT_EQ(codeOf(client, R"({"protocol":2,"command":"status"})"), "version");
  EXPECT_EQ(codeOf(client, R"({"protocol":1})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"teleport"})"), "unknown_command");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"status","verbose":true})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"scan","views":0})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"scan","exposure_us":"long"})"),
            "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"get","id":-3})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"get","id":1,"depth":"f64"})"),
            "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"get","id":1,"channels":["texture"]})"),
            "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"scan","record":"yes"})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"scan","start_deg":360})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"scan","start_deg":-1})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"get_frames"})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"get_frames","id":"1"})"), "bad_argument");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"get_frames","id":77})"), "not_found");
  // The command of earlier builds that answered not_implemented; recording is scan's field now.
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"record"})"), "unknown_command");

  const std::string oversized =
      R"({"protocol":1,"command":"status","pad":")" + std::string(2000, 'x') + "\"}";
  const json big = errorOf(client, {oversized});
  EXPECT_EQ(big["code"], "too_large");
  EXPECT_EQ(big["message"], "the request has " + std::to_string(oversized.size()) +
                                " bytes, more than the 1024 this daemon takes "
                                "(server.max_request_bytes)");

  // Unknown ids.
  const json missing = errorOf(client, {R"({"protocol":1,"command":"get","id":424242})"});
  EXPECT_EQ(missing["code"], "not_found");
  EXPECT_EQ(missing["message"], "get: no patch 424242 in the store");
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"delete","id":424242})"), "not_found");
  try {
    client.get(424242);
    ADD_FAILURE() << "no error";
  } catch (const client::ProtocolError& e) {
    EXPECT_EQ(e.code(), "not_found");
  }

  // One scan at a time: the second is refused while the first runs, and names it.
  const std::uint64_t scan = client.scan(kSceneViews);
  const json busy = errorOf(client, {R"({"protocol":1,"command":"scan"})"});
  EXPECT_EQ(busy["code"], "busy");
  EXPECT_CONTAINS(busy["message"].get<std::string>(),
                  "scan: scan " + std::to_string(scan) + " is running");
  EXPECT_EQ(client.cancel(), scan);
  ASSERT_TRUE(waitUntilIdle(client));
  const json last = client.status()["last_scan"];
  EXPECT_EQ(last["id"], scan);
  EXPECT_EQ(last["cancelled"], true);
  EXPECT_LT(last["stored"].get<int>(), kSceneViews);
  EXPECT_EQ(codeOf(client, R"({"protocol":1,"command":"cancel"})"), "not_scanning");

  // Still serving, and the store is as the scans left it.
  EXPECT_EQ(client.status()["state"], "idle");
  EXPECT_EQ(client.list().size(), std::size_t(last["stored"].get<int>()));
  EXPECT_TRUE(daemon.process().running());
}

TEST(Gridscand, ABadConfigIsRefusedNamingTheFileLineAndKey) {
  const auto dir = freshTestDir();
  const auto bad = dir / "bad.toml";
  std::ofstream(bad) << "[scan]\nviews = 4\nexposure = 100\n";
  const std::string expected = bad.string() +
                               ":3: unknown key 'scan.exposure' (the [scan] keys are: pattern, "
                               "views, exposure_us, frame_timeout_ms, decode_threads)";
  for (const char* option : {"--check-config", "--config"}) {
    ChildProcess check(daemonExecutable(), {option, bad.string()}, (dir / "log").string());
    EXPECT_EQ(check.wait(kPatience), 1) << option;
    EXPECT_EQ(check.output(), "gridscand: " + expected + "\n") << option;
  }
  const auto open_net = dir / "open.toml";
  std::ofstream(open_net) << "[server]\ncontrol = [\"tcp://0.0.0.0:5560\"]\n";
  ChildProcess refused(daemonExecutable(), {"--config", open_net.string()},
                       (dir / "log2").string());
  EXPECT_EQ(refused.wait(kPatience), 1);
  EXPECT_CONTAINS(refused.output(), open_net.string() +
                                        ":2: server.control[0]: 'tcp://0.0.0.0:5560': '0.0.0.0' "
                                        "is not a loopback address");
  const auto good = dir / "good.toml";
  std::ofstream(good) << testConfig(dir, "/tmp/unused");
  ChildProcess valid(daemonExecutable(), {"--check-config", good.string()},
                     (dir / "log3").string());
  EXPECT_EQ(valid.wait(kPatience), 0);
  EXPECT_EQ(valid.output(), good.string() + ": valid\n");
  // A device that does not open is named with its key.
  Daemon broken(dir, "[devices]\ncamera = \"teleporter:1\"\n", 0, false);
  EXPECT_FALSE(broken.ready());
  EXPECT_EQ(broken.process().wait(kPatience), 1);
  EXPECT_CONTAINS(broken.process().output(),
                  "gridscand: " + broken.config().string() +
                      ": devices.camera: camera 'teleporter:1': this program has no backend "
                      "'teleporter'");
}

}  // namespace
}  // namespace gridscan::testing

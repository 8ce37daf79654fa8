// More of the `gridscan` CLI against a live gridscand: `watch` follows scans on the stream (a line
// per view, nothing dropped by a reader that keeps up), `devices --daemon` says what the daemon
// has open, and `pull --format pcd|png` writes exports that read back as the stored patch.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "pipeline/io/organized_export.h"
#include "pipeline/io/png_depth.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/child_process.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"
#include "tests/support/test_environment.h"

namespace gridscan::testing {
namespace {

// Waits (100 ms a look, at most kPatience) until `child`'s output holds `text`.
bool waitForOutput(ChildProcess& child, const std::string& text) {
  for (auto waited = std::chrono::milliseconds(0); waited < kPatience;
       waited += std::chrono::milliseconds(100)) {
    if (child.output().find(text) != std::string::npos) return true;
    if (!child.running()) return child.output().find(text) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(GridscanCliWatch, ALineAPerViewAndNothingDropped) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  ChildProcess watch(cliExecutable(), {"watch", "--endpoint", daemon.control(), "--scans", "2"},
                     (dir / "watch.log").string());
  ASSERT_TRUE(waitForOutput(watch, "watching ipc://")) << watch.output();
  client::Client client(daemon.control());
  // The first scan makes sure the subscription has reached the daemon (ZeroMQ's slow joiner):
  // what the second one shows is then the whole stream.
  ASSERT_NE(scanAndWait(client, 1), 0u);
  const std::uint64_t second = scanAndWait(client, 2);
  ASSERT_EQ(second, 2u);
  ASSERT_EQ(watch.wait(kPatience).value_or(-1), 0) << watch.output();
  const std::string out = watch.output();
  const std::vector<nlohmann::json> patches = client.list(second);
  ASSERT_EQ(patches.size(), 2u);
  EXPECT_CONTAINS(out, "scan 2 started: 2 views");
  for (const nlohmann::json& p : patches)
    EXPECT_CONTAINS(out, "scan 2 view " + std::to_string(p["view"].get<int>()) + " of 2: patch " +
                             std::to_string(p["id"].get<int>()) + ", " +
                             std::to_string(p["valid_count"].get<long long>()) +
                             " points, patch received; dropped so far: 0 patches");
  EXPECT_CONTAINS(out, "scan 2 done: 2 of 2 views stored; received 2 view events and ");
  EXPECT_CONTAINS(out, "dropped 0 patches and 0 view events");
  EXPECT_CONTAINS(out, "watched 2 scans: 3 views, dropped 0 patches and 0 view events, 0 errors");

  const RunResult none =
      runGridscan({"watch", "--endpoint", "ipc://" + (dir / "nobody").string(), "--timeout", "0.5"},
                  dir / "none");
  EXPECT_EQ(none.status, 1);
  EXPECT_EQ(none.err, "gridscan: ipc://" + (dir / "nobody").string() +
                          ": no reply within 500 ms (is gridscand running there?)\n");
}

TEST(GridscanCliDevices, WhatTheDaemonHasOpen) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  const RunResult words =
      runGridscan({"devices", "--daemon", "--endpoint", daemon.control()}, dir / "words");
  ASSERT_EQ(words.status, 0) << words.err;
  EXPECT_CONTAINS(words.out, "gridscand at " + daemon.control() + " has open:");
  EXPECT_CONTAINS(words.out, "  camera       sim: 320x256 Mono8, exposure 10000 us, trigger ");
  EXPECT_CONTAINS(words.out, "  projector    sim: 912x1140");
  EXPECT_CONTAINS(words.out, "  stage        sim at 0 deg");
  EXPECT_CONTAINS(words.out, "  calibration  the simulation's true model");
  const RunResult json =
      runGridscan({"devices", "--daemon", "--json", "--endpoint", daemon.control()}, dir / "json");
  ASSERT_EQ(json.status, 0) << json.err;
  EXPECT_EQ(nlohmann::json::parse(json.out), client::Client(daemon.control()).devices());
  const RunResult both =
      runGridscan({"devices", "--daemon", "--sim", "--endpoint", daemon.control()}, dir / "both");
  EXPECT_EQ(both.status, 1);
  EXPECT_CONTAINS(both.err, "gridscan: devices: --sim lists this program's own simulated camera");
}

TEST(GridscanCliPull, PcdAndPngReadBackAsTheStoredPatch) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  ASSERT_EQ(scanAndWait(client, 1), 1u);
  const DepthPatch stored = client.get(1);
  for (const char* format : {"pcd", "png"}) {
    const RunResult pull = runGridscan(
        {"pull", "1", "--format", format, "--endpoint", daemon.control(), "--out", dir.string()},
        dir / format);
    ASSERT_EQ(pull.status, 0) << pull.err;
    EXPECT_CONTAINS(pull.out, "-> " + (dir / "patch-1.").string() + format);
  }
  const OrganizedPcd pcd = readOrganizedPcd(dir / "patch-1.pcd");
  const PngDepth png = readPngDepth(dir / "patch-1.png");
  ASSERT_EQ(pcd.points.width(), stored.width());
  ASSERT_EQ(png.depth_mm.height(), stored.height());
  std::size_t points = 0;
  for (int v = 0; v < stored.height(); ++v)
    for (int u = 0; u < stored.width(); ++u) {
      const float z = stored.depth()(u, v);
      if (std::isnan(z)) {
        ASSERT_TRUE(std::isnan(pcd.points(u, v)[2]) && std::isnan(png.depth_mm(u, v)));
        continue;
      }
      ++points;
      ASSERT_FLOAT_EQ(pcd.points(u, v)[2], z);
      ASSERT_NEAR(png.depth_mm(u, v), z, png.unit_mm / 2 + 1e-4);
    }
  EXPECT_EQ(points, stored.validCount());
  EXPECT_GT(points, 10000u);
}

}  // namespace
}  // namespace gridscan::testing

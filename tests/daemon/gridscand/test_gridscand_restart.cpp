// gridscand stopped with SIGTERM in the middle of a scan, then started again on the same spool:
// every patch stored before is listed and fetched bit for bit as it was, the daemon told systemd
// STOPPING=1, and new ids go on from the old ones.
#include <gtest/gtest.h>
#include <signal.h>

#include <map>
#include <thread>

#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/same_bits.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

using nlohmann::json;

TEST(Gridscand, ARestartAfterSigtermMidScanListsAndFetchesEveryStoredPatch) {
  const auto dir = freshTestDir();
  std::map<std::uint64_t, DepthPatch> before;
  bool was_scanning = false;
  std::uint64_t scan = 0;
  {
    Daemon daemon(dir);
    ASSERT_TRUE(daemon.ready());
    client::Client client(daemon.control());
    scan = client.scan(kSceneViews);
    // Fetch patches as they are stored; at the second, stop the daemon while it scans on.
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    while (before.size() < 2 && std::chrono::steady_clock::now() < deadline) {
      const json status = client.status();
      for (const json& p : client.list(scan))
        if (!before.count(p["id"])) before.emplace(p["id"], client.get(p["id"]));
      was_scanning = status["state"] == "scanning";
      if (before.size() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GE(before.size(), 2u);
    ASSERT_EQ(::kill(daemon.process().pid(), SIGTERM), 0);
    const std::optional<int> status = daemon.process().wait(kPatience);
    ASSERT_TRUE(status);
    EXPECT_EQ(*status, 0) << daemon.process().output();
    // Sent before it exited, so it is waiting in the socket.
    EXPECT_TRUE(daemon.notify().waitFor("STOPPING=1")) << "no STOPPING=1 before exiting";
  }
  std::printf("stopped with %zu patches fetched, %s\n", before.size(),
              was_scanning ? "mid-scan" : "the scan had ended");

  Daemon again(dir);
  ASSERT_TRUE(again.ready());
  client::Client client(again.control());
  const std::vector<json> listed = client.list(scan);
  std::printf("after the restart scan %llu has %zu patches\n",
              static_cast<unsigned long long>(scan), listed.size());
  std::map<std::uint64_t, json> by_id;
  for (const json& p : listed) by_id.emplace(p["id"], p);
  for (const auto& [id, patch] : before) {
    ASSERT_TRUE(by_id.count(id)) << "patch " << id << " was stored before the SIGTERM";
    const DepthPatch back = client.get(id);
    EXPECT_TRUE(sameBits(back.depth(), patch.depth())) << "patch " << id;
    EXPECT_TRUE(sameBits(*back.confidence(), *patch.confidence())) << "patch " << id;
    EXPECT_TRUE(sameBits(*back.texture(), *patch.texture())) << "patch " << id;
    EXPECT_EQ(back.metadata(), patch.metadata());
  }
  // Whatever else was listed (the view in hand at the SIGTERM) is whole too.
  for (const json& p : listed) EXPECT_NO_THROW(client.get(p["id"])) << p.dump();
  EXPECT_EQ(again.process().output().find("left alone"), std::string::npos)
      << "no spool file was damaged: " << again.process().output();

  const std::uint64_t next = client.scan(1);
  EXPECT_GT(next, scan) << "scan ids go on from the stored ones";
  ASSERT_TRUE(waitUntilIdle(client));
  const std::vector<json> newest = client.list(next);
  ASSERT_EQ(newest.size(), 1u);
  EXPECT_GT(newest[0]["id"].get<std::uint64_t>(), listed.back()["id"].get<std::uint64_t>());
}

}  // namespace
}  // namespace gridscan::testing

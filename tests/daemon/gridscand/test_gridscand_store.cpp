// gridscand's store stage (a thread of its own after the decode, issue 16): patches stored and
// their events sent in view order, each patch listable when its view_done arrives, a store error
// reaching the scan as its view's error while the other views go on, and store.zstd_level
// reaching the files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <variant>

#include "clients/client/client.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

using nlohmann::json;

// The events of one scan from `stream` until its scan_done; at each view_done, whether its patch
// was listed right then and its patch had come before it on the stream.
struct Followed {
  std::vector<json> events;
  std::vector<bool> listed_at_view_done;
  std::vector<bool> streamed_before_view_done;
};

Followed follow(client::Client& daemon, client::Subscriber& stream, std::uint64_t scan) {
  Followed f;
  std::vector<std::uint64_t> streamed;
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (std::chrono::steady_clock::now() < deadline) {
    auto message = stream.next(std::chrono::milliseconds(500));
    if (!message) continue;
    if (auto* patch = std::get_if<DepthPatch>(&*message)) {
      streamed.push_back(patch->metadata().patch_id);
      continue;
    }
    const json& event = std::get<json>(*message);
    if (event.value("scan_id", std::uint64_t(0)) != scan) continue;
    f.events.push_back(event);
    if (event["event"] == "view_done") {
      const std::uint64_t id = event["patch_id"];
      bool listed = false;
      for (const json& entry : daemon.list(scan)) listed = listed || entry["id"] == id;
      f.listed_at_view_done.push_back(listed);
      f.streamed_before_view_done.push_back(std::find(streamed.begin(), streamed.end(), id) !=
                                            streamed.end());
    }
    if (event["event"] == "scan_done") return f;
  }
  ADD_FAILURE() << "scan " << scan << " did not end";
  return f;
}

TEST(GridscandStore, PatchesAreStoredInViewOrderAndListableWhenTheirViewDoneArrives) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  client::Subscriber stream(daemon.stream());
  // Once a first scan is over, the subscription has reached the daemon.
  ASSERT_NE(scanAndWait(client, 1), 0u);

  constexpr int kViews = kSceneViews;
  const std::uint64_t scan = client.scan(kViews);
  const Followed f = follow(client, stream, scan);
  ASSERT_EQ(f.events.size(), std::size_t(kViews + 2)) << json(f.events).dump();
  EXPECT_EQ(f.events.front()["event"], "scan_started");
  std::uint64_t last_id = 0;
  for (int view = 0; view < kViews; ++view) {
    const json& e = f.events[std::size_t(view + 1)];
    ASSERT_EQ(e["event"], "view_done") << e.dump();
    EXPECT_EQ(e["view"], view);
    EXPECT_GT(e["patch_id"].get<std::uint64_t>(), last_id) << "ids in view order";
    last_id = e["patch_id"];
    // The event reports both stages' times; how long they take is the bench's business.
    EXPECT_TRUE(e["store_ms"].is_number()) << e.dump();
    EXPECT_TRUE(e["decode_ms"].is_number()) << e.dump();
    EXPECT_TRUE(f.listed_at_view_done[std::size_t(view)]) << "view " << view;
    EXPECT_TRUE(f.streamed_before_view_done[std::size_t(view)]) << "view " << view;
  }
  EXPECT_EQ(f.events.back()["event"], "scan_done");
  EXPECT_EQ(f.events.back()["stored"], kViews);
  const std::vector<json> listed = client.list(scan);
  ASSERT_EQ(listed.size(), std::size_t(kViews));
  for (int view = 0; view < kViews; ++view) EXPECT_EQ(listed[std::size_t(view)]["view"], view);
}

// A recorded view at 320x256 (its patch and 12 frames) is larger than the smallest byte bound, so
// the store refuses each; the scan is told of each view and goes on to the end.
TEST(GridscandStore, AStoreErrorReachesTheScanAsItsViewsError) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "", 0, true, false, "max_bytes = 1048576\n");
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  client::Subscriber stream(daemon.stream());
  ASSERT_NE(scanAndWait(client, 1), 0u);

  const std::uint64_t scan = client.scan(client::ScanOptions{.views = 2, .record = true});
  const Followed f = follow(client, stream, scan);
  std::vector<std::uint32_t> failed_views;
  for (const json& e : f.events) {
    EXPECT_NE(e["event"], "view_done") << e.dump();
    if (e["event"] != "error") continue;
    EXPECT_EQ(e["code"], "view_error");
    EXPECT_NE(e["message"].get<std::string>().find("(store.max_bytes)"), std::string::npos)
        << e.dump();
    failed_views.push_back(e["view"]);
  }
  EXPECT_EQ(failed_views, (std::vector<std::uint32_t>{0, 1}));
  ASSERT_FALSE(f.events.empty());
  EXPECT_EQ(f.events.back()["event"], "scan_done");
  EXPECT_EQ(f.events.back()["stored"], 0);
  EXPECT_EQ(f.events.back()["failed"], true);
  EXPECT_TRUE(client.list(scan).empty());
  EXPECT_EQ(client.status()["errors"], 2);
  const std::uint64_t next = scanAndWait(client, 1);
  ASSERT_NE(next, 0u);
  EXPECT_EQ(client.list(next).size(), 1u) << "the next scan is stored";
}

// The same view stored at zstd level 1 and 19: the higher level's file is the smaller.
TEST(GridscandStore, TheStoresZstdLevelIsTheConfigs) {
  const auto dir = freshTestDir();
  std::uint64_t bytes[2] = {};
  const int levels[2] = {1, 19};
  for (int i = 0; i < 2; ++i) {
    const auto sub = dir / ("level-" + std::to_string(levels[i]));
    std::filesystem::create_directories(sub);
    Daemon daemon(sub, "", 0, true, false, "zstd_level = " + std::to_string(levels[i]) + "\n");
    ASSERT_TRUE(daemon.ready());
    client::Client client(daemon.control());
    ASSERT_NE(scanAndWait(client, 1), 0u);
    const json entry = client.list().at(0);
    bytes[i] = entry["bytes"];
    client.get(entry["id"]);  // every checksum checked
  }
  std::printf("a patch: %llu bytes at zstd level 1, %llu at 19\n",
              static_cast<unsigned long long>(bytes[0]), static_cast<unsigned long long>(bytes[1]));
  EXPECT_LT(bytes[1], bytes[0]);
}

}  // namespace
}  // namespace gridscan::testing

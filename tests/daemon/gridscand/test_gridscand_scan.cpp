// gridscand end to end on the simulated rig: a 4-view turntable scan through the C++ client, each
// patch's depth against the simulator's truth within the decoding tolerance, its metadata and pose
// guess, the stream's copy of each patch equal to the stored one, and the get options.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <variant>

#include "clients/client/client.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/same_bits.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

using nlohmann::json;

constexpr int kViews = 4;

// Until the daemon is idle again, gathering what the stream brings meanwhile.
void awaitIdle(client::Client& daemon, client::Subscriber& stream, std::vector<json>& events,
               std::map<std::uint64_t, DepthPatch>& patches) {
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto message = stream.next(std::chrono::milliseconds(500))) {
      if (auto* event = std::get_if<json>(&*message))
        events.push_back(*event);
      else {
        DepthPatch& p = std::get<DepthPatch>(*message);
        patches.emplace(p.metadata().patch_id, std::move(p));
      }
      continue;
    }
    if (daemon.status()["state"] == "idle") return;
  }
  FAIL() << "the scan did not end";
}

TEST(Gridscand, AScanThroughTheClientMatchesTheSimulatorsTruth) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  client::Subscriber stream(daemon.stream());
  std::vector<json> events;
  std::map<std::uint64_t, DepthPatch> streamed;
  // A first, one-view scan: once it is over the subscription has long reached the daemon, so the
  // stream of the scan under test is whole.
  const std::uint64_t warm_up = client.scan(1);
  awaitIdle(client, stream, events, streamed);
  events.clear();
  streamed.clear();

  const std::uint64_t scan = client.scan(kViews);
  EXPECT_EQ(scan, warm_up + 1);
  awaitIdle(client, stream, events, streamed);

  const std::vector<json> listed = client.list(scan);
  ASSERT_EQ(listed.size(), std::size_t(kViews));
  for (int view = 0; view < kViews; ++view) {
    const json& entry = listed[std::size_t(view)];
    EXPECT_EQ(entry["scan_id"], scan);
    EXPECT_EQ(entry["view"], view);
    const DepthPatch patch = client.get(entry["id"]);
    EXPECT_EQ(patch.metadata().patch_id, entry["id"].get<std::uint64_t>());
    EXPECT_EQ(patch.metadata().scan_id, scan);
    EXPECT_EQ(patch.metadata().view, std::uint32_t(view));
    EXPECT_EQ(patch.metadata().exposure_us, 10000);
    EXPECT_EQ(patch.metadata().pattern,
              "het:steps=4;periods=20,22,24;orient=v;bits=8;gamma=2.2;size=912x1140");
    EXPECT_GT(patch.metadata().timestamp_ns, 0);
    EXPECT_TRUE(patch.pose().matrix().isApprox(truthPose(std::uint32_t(view), kViews).matrix()))
        << "the pose guess is the stage's, the scene view's camera pose";
    ASSERT_TRUE(patch.confidence() && patch.texture());

    // The decode tests' tolerance (tests/pipeline/test_decode.cpp): depth noise of 15-40 um, so
    // an RMS under 0.1 mm over the pixels valid in both, and nearly every lit pixel decoded.
    const TruthComparison truth = compareWithTruth(patch, kViews);
    std::printf("view %d: %zu of %zu truth pixels decoded, RMS %.1f um, %zu decoded off truth\n",
                view, truth.both, truth.truth_valid, 1e3 * truth.rms_mm, truth.decoded_only);
    EXPECT_GT(double(truth.both), 0.95 * double(truth.truth_valid)) << "view " << view;
    EXPECT_LT(truth.rms_mm, 0.1) << "view " << view;
    EXPECT_EQ(truth.decoded_only, 0u) << "view " << view;

    ASSERT_TRUE(streamed.count(patch.metadata().patch_id)) << "view " << view << " not streamed";
    const DepthPatch& live = streamed.at(patch.metadata().patch_id);
    EXPECT_TRUE(sameBits(live.depth(), patch.depth()));
    EXPECT_TRUE(sameBits(*live.confidence(), *patch.confidence()));
    EXPECT_EQ(live.metadata(), patch.metadata());
  }

  // The events of the scan, in order: started, a view_done per view, done.
  ASSERT_EQ(events.size(), std::size_t(kViews + 2));
  EXPECT_EQ(events.front()["event"], "scan_started");
  EXPECT_EQ(events.front()["views"], kViews);
  for (int view = 0; view < kViews; ++view) {
    EXPECT_EQ(events[std::size_t(view + 1)]["event"], "view_done");
    EXPECT_EQ(events[std::size_t(view + 1)]["view"], view);
    EXPECT_EQ(events[std::size_t(view + 1)]["patch_id"], listed[std::size_t(view)]["id"]);
  }
  EXPECT_EQ(events.back()["event"], "scan_done");
  EXPECT_EQ(events.back()["stored"], kViews);
  EXPECT_EQ(events.back()["cancelled"], false);

  const json status = client.status();
  EXPECT_EQ(status["last_scan"]["id"], scan);
  EXPECT_EQ(status["store"]["patches"], kViews + 1);
  EXPECT_EQ(status["errors"], 0);
}

TEST(Gridscand, GetGivesU16DepthAndTheChannelsAskedFor) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  ASSERT_NE(scanAndWait(client, 1), 0u);
  const std::uint64_t id = client.list().at(0)["id"];
  const DepthPatch full = client.get(id);
  const DepthPatch slim = client.get(id, {.u16 = true, .channels = {"depth"}});
  EXPECT_FALSE(slim.confidence());
  EXPECT_FALSE(slim.texture());
  ASSERT_EQ(slim.validCount(), full.validCount());
  // The u16 encoding's step over this depth range, and its documented bound.
  float lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < full.depth().size(); ++i)
    if (!std::isnan(full.depth()[i])) {
      lo = std::min(lo, full.depth()[i]);
      hi = std::max(hi, full.depth()[i]);
    }
  const double scale = (double(hi) - double(lo)) / 65534;
  double worst = 0;
  for (std::size_t i = 0; i < full.depth().size(); ++i)
    if (!std::isnan(full.depth()[i]))
      worst = std::max(worst, std::abs(double(slim.depth()[i]) - double(full.depth()[i])));
  EXPECT_LE(worst, (scale / 2 + 0x1p-24 * double(hi)) * (1 + 0x1p-20));
  EXPECT_GT(worst, 0) << "u16 is lossy: the depth was re-encoded, not sent as stored";
  const DepthPatch textured = client.get(id, {.channels = {"depth", "texture"}});
  EXPECT_FALSE(textured.confidence());
  ASSERT_TRUE(textured.texture());
  EXPECT_TRUE(sameBits(*textured.texture(), *full.texture()));
}

}  // namespace
}  // namespace gridscan::testing

// gridscand's recorded scans (docs/protocol.md, scan's `record`, get_frames): the frame set of each
// view is stored beside its patch, listed with its bytes, fetched whole, counted in the store's
// byte bound, kept across a restart and deleted with its patch; the CLI pulls it as the frame-set
// directory that `gridscan decode` re-decodes offline into the streamed patch's depth, bit for bit.
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/io/gsp_file.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/same_bits.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

using nlohmann::json;

std::uint64_t recordAndWait(client::Client& daemon, int views) {
  const std::uint64_t id = daemon.scan(client::ScanOptions{.views = views, .record = true});
  return waitUntilIdle(daemon) ? id : 0;
}

std::uint64_t storedBytes(const std::vector<json>& patches) {
  std::uint64_t sum = 0;
  for (const json& p : patches)
    sum += p["bytes"].get<std::uint64_t>() + p["frame_set_bytes"].get<std::uint64_t>();
  return sum;
}

std::string framesDirName(std::uint64_t id) {
  char name[32];
  std::snprintf(name, sizeof name, "%012llu.frames", static_cast<unsigned long long>(id));
  return name;
}

TEST(GridscandRecord, ARecordedScanStoresEachViewsFrameSetAndAPlainOneDoesNot) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  const json devices = client.devices();

  const std::uint64_t scan = recordAndWait(client, 2);
  ASSERT_NE(scan, 0u);
  const std::vector<json> recorded = client.list(scan);
  ASSERT_EQ(recorded.size(), 2u);
  for (const json& p : recorded) {
    const std::uint64_t id = p["id"];
    EXPECT_TRUE(p["frame_set"].get<bool>()) << p.dump();
    EXPECT_GT(p["frame_set_bytes"].get<std::uint64_t>(), 0u) << p.dump();
    EXPECT_TRUE(std::filesystem::is_directory(daemon.spool() / framesDirName(id)));
    const FrameSet frames = client.getFrames(id);
    EXPECT_EQ(int(frames.frames.size()), devices["patterns"].get<int>());
    EXPECT_EQ(frames.sequence.text(), devices["pattern"]);
    EXPECT_EQ(frames.width(), kSensorWidth);
    EXPECT_EQ(frames.height(), kSensorHeight);
    // The frame set's metadata is its patch's: the same ids, time, exposure and pattern.
    EXPECT_EQ(frames.metadata, client.get(id).metadata());
    std::printf("patch %llu: %llu bytes, its frame set %llu bytes (%zu frames)\n",
                static_cast<unsigned long long>(id), p["bytes"].get<unsigned long long>(),
                p["frame_set_bytes"].get<unsigned long long>(), frames.frames.size());
  }
  EXPECT_EQ(client.status()["store"]["bytes"].get<std::uint64_t>(), storedBytes(recorded))
      << "the store's bytes count the frame sets";

  const std::uint64_t plain = scanAndWait(client, 1);
  const std::vector<json> unrecorded = client.list(plain);
  ASSERT_EQ(unrecorded.size(), 1u);
  EXPECT_FALSE(unrecorded[0]["frame_set"].get<bool>());
  EXPECT_EQ(unrecorded[0]["frame_set_bytes"], 0);
  try {
    client.getFrames(unrecorded[0]["id"]);
    ADD_FAILURE() << "get_frames of a patch without a frame set answered";
  } catch (const client::ProtocolError& e) {
    EXPECT_EQ(e.code(), "not_found");
    EXPECT_CONTAINS(e.what(), "has no frame set (its scan did not record)");
  }

  // Delete removes the frame set with its patch, and the store's bytes both.
  const std::uint64_t first = recorded[0]["id"];
  client.remove(first);
  EXPECT_FALSE(std::filesystem::exists(daemon.spool() / framesDirName(first)));
  const std::vector<json> left = client.list();
  EXPECT_EQ(client.status()["store"]["bytes"].get<std::uint64_t>(), storedBytes(left));
  EXPECT_THROW(client.getFrames(first), client::ProtocolError);
}

// The frame set pulled by the CLI, decoded offline with the daemon's rig model (the simulation's,
// written by `gridscan sim rig`), is the patch the daemon streamed: the same frames into the same
// decoder give the same floats, so bit for bit, with no tolerance to derive.
TEST(GridscandRecord, APulledFrameSetDecodesOfflineToTheStreamedPatch) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  const RunResult scan = runGridscan(
      {"scan", "--record", "--views", "2", "--endpoint", daemon.control()}, dir / "scan");
  ASSERT_EQ(scan.status, 0) << scan.out << scan.err;
  EXPECT_CONTAINS(scan.out, "scan 1 done: patches 1 2");
  const RunResult pull = runGridscan({"pull", "--scan", "1", "--frames", "--out",
                                      (dir / "out").string(), "--endpoint", daemon.control()},
                                     dir / "pull");
  ASSERT_EQ(pull.status, 0) << pull.err;
  EXPECT_CONTAINS(pull.out, "patch 2: frame set of ");
  const RunResult rig = runGridscan(
      {"sim", "rig", "--sensor", std::to_string(kSensorWidth) + "x" + std::to_string(kSensorHeight),
       "-o", (dir / "rig.json").string()},
      dir / "rig");
  ASSERT_EQ(rig.status, 0) << rig.err;

  client::Client client(daemon.control());
  for (const std::uint64_t id : {1u, 2u}) {
    const std::string name = "patch-" + std::to_string(id);
    const RunResult decode =
        runGridscan({"decode", (dir / "out" / (name + ".frames")).string(), "--calib",
                     (dir / "rig.json").string(), "-o", (dir / (name + ".offline.gsp")).string()},
                    dir / ("decode-" + std::to_string(id)));
    ASSERT_EQ(decode.status, 0) << decode.out << decode.err;
    const DepthPatch offline = readPatchFile(dir / (name + ".offline.gsp"));
    const DepthPatch streamed = client.get(id);
    expectSameBits(offline.depth(), streamed.depth(), name.c_str());
    EXPECT_TRUE(sameBits(*offline.confidence(), *streamed.confidence())) << name;
    EXPECT_TRUE(sameBits(*offline.texture(), *streamed.texture())) << name;
    EXPECT_EQ(offline.metadata(), streamed.metadata()) << name;
    EXPECT_LT(compareWithTruth(offline, 2).rms_mm, 0.1) << name;
  }

  // A scan that did not record has nothing to pull, and nothing is written.
  ASSERT_NE(scanAndWait(client, 1), 0u);
  const RunResult none = runGridscan({"pull", "--scan", "2", "--frames", "--out",
                                      (dir / "none-out").string(), "--endpoint", daemon.control()},
                                     dir / "none");
  EXPECT_EQ(none.status, 1);
  EXPECT_EQ(none.err,
            "gridscan: pull: patch 3 of scan 2 has no frame set (its scan did not record: gridscan "
            "scan --record)\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "none-out"));
  const RunResult one = runGridscan({"pull", "3", "--frames", "--out", (dir / "one-out").string(),
                                     "--endpoint", daemon.control()},
                                    dir / "one");
  EXPECT_EQ(one.status, 1);
  EXPECT_EQ(one.err,
            "gridscan: get_frames: patch 3 has no frame set (its scan did not record) "
            "[not_found]\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "one-out" / "patch-3.gsp"));
}

// store.max_bytes bounds the patches and their frame sets together: a bound that holds two plain
// patches holds only one recorded one, and retention removes the older frame set with its patch.
TEST(GridscandRecord, TheStoresByteBoundCountsFrameSets) {
  const auto dir = freshTestDir();
  std::uint64_t patch_bytes = 0, frame_bytes = 0;
  {
    std::filesystem::create_directories(dir / "probe");
    Daemon probe(dir / "probe");
    ASSERT_TRUE(probe.ready());
    client::Client client(probe.control());
    ASSERT_NE(recordAndWait(client, 1), 0u);
    const json entry = client.list().at(0);
    patch_bytes = entry["bytes"];
    frame_bytes = entry["frame_set_bytes"];
  }
  // Two plain patches of view 0 fit (2P <= 1.5 (P + F) while P <= 3F); two recorded ones do not.
  ASSERT_LE(patch_bytes, 3 * frame_bytes) << "the bound below assumes a frame set this large";
  const std::uint64_t bound = (patch_bytes + frame_bytes) * 3 / 2;
  std::printf("patch %llu bytes, frame set %llu bytes, store.max_bytes %llu\n",
              static_cast<unsigned long long>(patch_bytes),
              static_cast<unsigned long long>(frame_bytes), static_cast<unsigned long long>(bound));
  std::filesystem::create_directories(dir / "bounded");
  Daemon daemon(dir / "bounded", "", 0, true, false, "max_bytes = " + std::to_string(bound) + "\n");
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  ASSERT_NE(scanAndWait(client, 1), 0u);
  ASSERT_NE(scanAndWait(client, 1), 0u);
  EXPECT_EQ(client.list().size(), 2u) << "two plain patches fit";

  ASSERT_NE(recordAndWait(client, 1), 0u);
  ASSERT_NE(recordAndWait(client, 1), 0u);
  const std::vector<json> left = client.list();
  ASSERT_EQ(left.size(), 1u) << "only the newest recorded patch fits";
  EXPECT_EQ(left[0]["id"], 4);
  EXPECT_TRUE(left[0]["frame_set"].get<bool>());
  EXPECT_FALSE(std::filesystem::exists(daemon.spool() / framesDirName(3)));
  EXPECT_TRUE(std::filesystem::is_directory(daemon.spool() / framesDirName(4)));
  const std::uint64_t bytes = client.status()["store"]["bytes"];
  EXPECT_EQ(bytes, storedBytes(left));
  EXPECT_LE(bytes, bound);
}

// A restart lists every recorded patch with its frame set, fetched as it was; it removes what an
// interrupted add or delete left (a frame set without its .gsp, a staging directory) and leaves a
// frame set whose .gsp it cannot read where it is.
TEST(GridscandRecord, ARestartKeepsFrameSetsAndRemovesWhatAnInterruptedWriteLeft) {
  const auto dir = freshTestDir();
  std::vector<json> before;
  std::vector<FrameSet> frames;
  {
    Daemon daemon(dir);
    ASSERT_TRUE(daemon.ready());
    client::Client client(daemon.control());
    ASSERT_NE(recordAndWait(client, 2), 0u);
    before = client.list();
    for (const json& p : before) frames.push_back(client.getFrames(p["id"]));
  }
  ASSERT_EQ(before.size(), 2u);
  const std::filesystem::path spool = dir / "spool";
  std::filesystem::create_directories(spool / framesDirName(50));  // an add cut before its .gsp
  std::ofstream(spool / framesDirName(50) / "frames.json") << "{}";
  std::filesystem::create_directories(spool / ".000000000051.frames.tmp-1-1");
  std::ofstream(spool / ".000000000051.frames.tmp-1-1" / "frame_00.png") << "partial";
  std::filesystem::create_directories(spool / framesDirName(60));  // its .gsp is damaged
  std::ofstream(spool / "000000000060.gsp") << "not a patch";

  Daemon again(dir);
  ASSERT_TRUE(again.ready());
  client::Client client(again.control());
  const std::vector<json> after = client.list();
  EXPECT_EQ(after, before);
  for (std::size_t i = 0; i < after.size(); ++i) {
    const FrameSet back = client.getFrames(after[i]["id"]);
    ASSERT_EQ(back.frames.size(), frames[i].frames.size());
    for (std::size_t k = 0; k < back.frames.size(); ++k)
      EXPECT_TRUE(sameBits(back.frames[k], frames[i].frames[k])) << "frame " << k;
    EXPECT_EQ(back.metadata, frames[i].metadata);
  }
  EXPECT_EQ(client.status()["store"]["bytes"].get<std::uint64_t>(), storedBytes(after));
  EXPECT_FALSE(std::filesystem::exists(spool / framesDirName(50)));
  EXPECT_FALSE(std::filesystem::exists(spool / ".000000000051.frames.tmp-1-1"));
  EXPECT_TRUE(std::filesystem::is_directory(spool / framesDirName(60)));
  EXPECT_TRUE(std::filesystem::exists(spool / "000000000060.gsp"));
}

}  // namespace
}  // namespace gridscan::testing

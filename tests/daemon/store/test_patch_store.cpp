// PatchStore on a real spool directory: patches come back as they went in, ids are never reused,
// retention keeps both bounds, a reopened store lists every patch, a killed writer's temporary file
// is cleared and a damaged file is reported, not deleted.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "daemon/store/patch_store.h"
#include "pipeline/io/gsp_file.h"
#include "tests/support/error_text.h"
#include "tests/support/same_bits.h"
#include "tests/support/test_dir.h"

namespace gridscan::daemon {
namespace {

using gridscan::testing::freshTestDir;
using gridscan::testing::sameBits;

// A small patch whose depth says which one it is: a ramp offset by `seed`, a NaN corner.
DepthPatch makePatch(int seed, std::uint32_t view = 0) {
  CameraIntrinsics c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 80;
  c.cx = 31.5;
  c.cy = 23.5;
  DepthPatch patch(CameraModel::shared(c));
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u)
      patch.depth()(u, v) = 300.0f + float(seed) + 0.01f * float(u * v);
  patch.depth()(0, 0) = NAN;
  Grid<float> confidence(c.width, c.height);
  for (std::size_t i = 0; i < confidence.size(); ++i) confidence[i] = float(i % 7);
  patch.setConfidence(std::move(confidence));
  patch.metadata().scan_id = 7;
  patch.metadata().view = view;
  patch.metadata().exposure_us = 1234;
  patch.metadata().pattern = "het:steps=4";
  return patch;
}

// The frames of a 64x48 view under a 3-step, 2-period sequence (for a 200x100 projector): noise
// whose samples say `seed`.
FrameSet makeFrames(int seed) {
  FrameSet frames;
  frames.sequence = PatternSequence::parse("het:steps=3;periods=20,22;size=200x100");
  for (int k = 0; k < frames.sequence.count(); ++k) {
    Image8 image(64, 48);
    for (std::size_t i = 0; i < image.size(); ++i)
      image[i] = std::uint8_t((i * 2654435761u + std::size_t(k + seed)) >> 24);
    frames.frames.emplace_back(std::move(image));
  }
  frames.metadata.scan_id = 7;
  return frames;
}

// A frame set is kept beside its patch, counted in the byte bound with it, and fetched as stored;
// one that does not fit the bound with its patch is refused whole, leaving the store as it was.
TEST(PatchStore, AFrameSetIsStoredCountedAndRefusedWithItsPatch) {
  const auto dir = freshTestDir();
  PatchStore probe(dir / "probe", {});
  const AddResult sized = probe.add(makePatch(1), {}, makeFrames(1));
  ASSERT_TRUE(sized.patch.frame_set);
  EXPECT_GT(sized.patch.frame_set_bytes, 0u);
  EXPECT_EQ(probe.bytes(), sized.patch.bytes + sized.patch.frame_set_bytes);
  const std::optional<std::vector<StoredFile>> files = probe.readFrameSetFiles(1);
  ASSERT_TRUE(files);
  ASSERT_EQ(files->size(), 1u + std::size_t(makeFrames(1).sequence.count()));
  EXPECT_EQ(files->front().name, "frames.json");
  EXPECT_FALSE(probe.readFrameSetFiles(2));

  // Room for the patch alone, not for it with its frame set.
  PatchStore store(dir / "spool",
                   {.max_bytes = sized.patch.bytes + sized.patch.frame_set_bytes / 2});
  EXPECT_CONTAINS(gridscan::testing::errorOf([&] { store.add(makePatch(1), {}, makeFrames(1)); }),
                  "bytes with its frame set, more than the store's bound of");
  EXPECT_EQ(store.count(), 0u);
  EXPECT_EQ(store.bytes(), 0u);
  EXPECT_FALSE(std::filesystem::exists(store.framesPathOf(1)));
  EXPECT_FALSE(std::filesystem::exists(store.pathOf(1)));
  const AddResult plain = store.add(makePatch(2));
  EXPECT_EQ(plain.patch.id, 2u) << "the refused add used its id up";
  EXPECT_FALSE(plain.patch.frame_set);
}

TEST(PatchStore, APatchComesBackAsItWentIn) {
  const auto dir = freshTestDir();
  PatchStore store(dir / "spool", {});
  const DepthPatch patch = makePatch(1, 3);
  const AddResult added = store.add(patch);
  EXPECT_EQ(added.patch.id, 1u);
  EXPECT_EQ(added.patch.metadata.scan_id, 7u);
  EXPECT_EQ(added.patch.metadata.view, 3u);
  EXPECT_EQ(added.patch.metadata.patch_id, 1u);
  EXPECT_EQ(added.patch.valid_count, patch.validCount());
  EXPECT_EQ(added.patch.channels, (std::vector<std::string>{"depth", "confidence"}));
  EXPECT_EQ(added.patch.bytes, std::filesystem::file_size(store.pathOf(1)));
  EXPECT_EQ(store.bytes(), added.patch.bytes);
  const std::optional<DepthPatch> back = store.read(1);
  ASSERT_TRUE(back);
  EXPECT_TRUE(sameBits(back->depth(), patch.depth()));
  EXPECT_TRUE(sameBits(*back->confidence(), *patch.confidence()));
  EXPECT_EQ(back->metadata().patch_id, 1u);
  const std::optional<EncodedPatch> encoded = store.readEncoded(1);
  ASSERT_TRUE(encoded);
  EXPECT_EQ(encoded->header, added.encoded.header);
  EXPECT_EQ(encoded->channels, added.encoded.channels);
  EXPECT_FALSE(store.read(2));
  EXPECT_FALSE(store.find(2));
  EXPECT_EQ(gridscan::testing::filesIn(dir / "spool"),
            (std::vector<std::string>{"000000000001.gsp", "last_id"}))
      << "nothing but the patch and the id counter: no temporary file left";
}

// With stream options the patch is encoded once more, its id set, while the file keeps the store's
// encoding: the stream's raw channels decode to the stored patch bit for bit.
TEST(PatchStore, AStreamEncodingIsTheSamePatchInOtherBytes) {
  const auto dir = freshTestDir();
  PatchStore store(dir / "spool", {});
  EXPECT_FALSE(store.add(makePatch(1)).stream) << "no stream options, no second encoding";
  const AddResult added = store.add(makePatch(2), {}, std::nullopt, GspOptions{.compress = false});
  ASSERT_TRUE(added.stream);
  const GspHeader streamed = parseGspHeader(added.stream->header, "stream");
  const GspHeader stored = parseGspHeader(added.encoded.header, "stored");
  EXPECT_EQ(streamed.metadata.patch_id, 2u);
  ASSERT_EQ(streamed.channels.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(streamed.channels[i].encoding, GspChannel::Encoding::Raw);
    EXPECT_EQ(stored.channels[i].encoding, GspChannel::Encoding::Zstd);
  }
  EXPECT_EQ(store.readEncoded(2)->channels, added.encoded.channels);
  std::vector<std::span<const std::uint8_t>> channels(added.stream->channels.begin(),
                                                      added.stream->channels.end());
  const DepthPatch live = decodePatch(streamed, channels, "stream");
  const DepthPatch back = *store.read(2);
  EXPECT_TRUE(sameBits(live.depth(), back.depth()));
  EXPECT_TRUE(sameBits(*live.confidence(), *back.confidence()));
  EXPECT_EQ(live.metadata(), back.metadata());
}

TEST(PatchStore, RetentionKeepsTheCountAndByteBoundsByDroppingTheOldest) {
  const auto dir = freshTestDir();
  PatchStore probe(dir / "probe", {});
  const std::uint64_t one = probe.add(makePatch(0)).patch.bytes;

  PatchStore by_count(dir / "count", {.max_bytes = 1 << 30, .max_patches = 3});
  for (int i = 0; i < 5; ++i) by_count.add(makePatch(i));
  std::vector<std::uint64_t> ids;
  for (const StoredPatch& p : by_count.list()) ids.push_back(p.id);
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{3, 4, 5}));
  EXPECT_FALSE(std::filesystem::exists(by_count.pathOf(2)));

  // Room for two patches and a half: the third add removes the first.
  PatchStore by_bytes(dir / "bytes", {.max_bytes = one * 5 / 2 + 100, .max_patches = 100});
  EXPECT_TRUE(by_bytes.add(makePatch(0)).removed.empty());
  EXPECT_TRUE(by_bytes.add(makePatch(0)).removed.empty());
  EXPECT_EQ(by_bytes.add(makePatch(0)).removed, std::vector<std::uint64_t>{1});
  EXPECT_LE(by_bytes.bytes(), by_bytes.limits().max_bytes);
  EXPECT_EQ(by_bytes.count(), 2u);

  PatchStore tiny(dir / "tiny", {.max_bytes = 1000, .max_patches = 100});
  EXPECT_CONTAINS(gridscan::testing::errorOf([&] { tiny.add(makePatch(0)); }),
                  "bytes, more than the store's bound of 1000 (store.max_bytes)");
  EXPECT_EQ(tiny.count(), 0u);
}

TEST(PatchStore, AReopenedStoreListsEveryPatchAndNeverReusesAnId) {
  const auto dir = freshTestDir();
  std::vector<StoredPatch> before;
  {
    PatchStore store(dir, {});
    for (int i = 0; i < 4; ++i) store.add(makePatch(i, std::uint32_t(i)));
    EXPECT_TRUE(store.remove(4));
    EXPECT_FALSE(store.remove(4));
    EXPECT_TRUE(store.remove(2));
    before = store.list();
  }
  // A writer killed before its rename leaves a temporary file; a stray file is someone else's.
  std::ofstream(dir / ".000000000009.gsp.tmp-123-0") << "half a patch";
  std::ofstream(dir / "notes.txt") << "not a patch";
  PatchStore store(dir, {});
  const std::vector<StoredPatch> after = store.list();
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].id, before[i].id);
    EXPECT_EQ(after[i].metadata, before[i].metadata);
    EXPECT_EQ(after[i].bytes, before[i].bytes);
    const std::optional<DepthPatch> p = store.read(after[i].id);
    ASSERT_TRUE(p);
    EXPECT_TRUE(sameBits(p->depth(), makePatch(int(after[i].metadata.view)).depth()));
  }
  EXPECT_TRUE(store.problems().empty());
  EXPECT_FALSE(std::filesystem::exists(dir / ".000000000009.gsp.tmp-123-0"));
  EXPECT_TRUE(std::filesystem::exists(dir / "notes.txt"));
  EXPECT_EQ(store.add(makePatch(9)).patch.id, 5u) << "4 was given out before, though deleted";
}

TEST(PatchStore, ADamagedFileIsReportedAndLeftAlone) {
  const auto dir = freshTestDir();
  {
    PatchStore store(dir, {});
    store.add(makePatch(1));
    store.add(makePatch(2));
  }
  // Cut the second file short, as a disk that lost its tail would.
  const auto second = dir / "000000000002.gsp";
  std::filesystem::resize_file(second, std::filesystem::file_size(second) - 10);
  PatchStore store(dir, {});
  ASSERT_EQ(store.count(), 1u);
  EXPECT_EQ(store.list().front().id, 1u);
  ASSERT_EQ(store.problems().size(), 1u);
  EXPECT_CONTAINS(store.problems().front(), second.string());
  EXPECT_CONTAINS(store.problems().front(), "(truncated)");
  EXPECT_TRUE(std::filesystem::exists(second));
  EXPECT_EQ(store.add(makePatch(3)).patch.id, 3u);
}

}  // namespace
}  // namespace gridscan::daemon

// The .gsp encoding round trip, on the wire and in files, for every depth dtype and encoding.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/checksum.h"
#include "pipeline/io/depth_u16.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/gsp_format.h"
#include "sim/scaled_sensor.h"
#include "sim/sphere_on_plane.h"
#include "tests/support/same_bits.h"
#include "tests/support/test_dir.h"
#include "tests/support/test_environment.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;
using testing::sameBits;

std::vector<std::span<const std::uint8_t>> spans(const EncodedPatch& encoded) {
  return {encoded.channels.begin(), encoded.channels.end()};
}

// The default camera at a quarter of its resolution: the same lens and field of view with 16 times
// fewer pixels, so the scene renders quickly in Debug+ASan builds.
CameraIntrinsics quarterDefaultCamera() {
  return sim::withSensor(sim::RigSpec{}, 320, 256).camera.intrinsics;
}

// The sphere-on-plane patch of that camera with a pose, metadata, a confidence
// (fringe modulation falling off with the angle) and a texture (mean intensity with albedo).
class GspRoundTrip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    camera_ = CameraModel::shared(quarterDefaultCamera());
    patch_ = std::make_unique<DepthPatch>(sim::renderDepth(sim::SphereOnPlane{}, camera_));
    Grid<float> confidence(patch_->width(), patch_->height());
    Grid<float> texture(patch_->width(), patch_->height());
    for (int v = 0; v < patch_->height(); ++v)
      for (int u = 0; u < patch_->width(); ++u) {
        const float d = patch_->depth()(u, v);
        confidence(u, v) = std::isnan(d) ? 0.0f : 0.9f - 0.4f * (d - 360.0f) / 90.0f;
        texture(u, v) = 0.35f + 0.25f * std::sin(0.031f * u) * std::cos(0.027f * v) +
                        (std::isnan(d) ? 0.0f : 0.2f);
      }
    patch_->setConfidence(std::move(confidence));
    patch_->setTexture(std::move(texture));
    patch_->setPose(Pose::fromAxisAngle({0.1, -0.25, 0.3}, {12.5, -7.25, 1.0 / 3.0}));
    patch_->metadata() = {
        0xFFFF'FFFF'FFFF'FFF0ull,     42,        7,
        -1'234'567'890'123'456'789ll, 1.0 / 7.0, "phase-shift \"4+4\" f=[1,8,64] \xc3\xbc"};
  }
  // A directory of each test's own: ctest runs the suite's tests in parallel processes, and one
  // test's check for temporary files saw another's, in a shared directory.
  void SetUp() override { dir_ = testing::freshTestDir(); }
  static void TearDownTestSuite() {
    patch_.reset();
    camera_.reset();
  }

  static void expectSameExceptDepth(const DepthPatch& got, const DepthPatch& want) {
    EXPECT_EQ(got.cameraPtr().get(), want.cameraPtr().get());  // one ray table per camera
    EXPECT_EQ(got.pose().rotation, want.pose().rotation);      // exact, not approximately
    EXPECT_EQ(got.pose().translation, want.pose().translation);
    EXPECT_EQ(got.metadata(), want.metadata());
    ASSERT_EQ(got.hasConfidence(), want.hasConfidence());
    ASSERT_EQ(got.hasTexture(), want.hasTexture());
    if (want.hasConfidence()) {
      EXPECT_TRUE(sameBits(*got.confidence(), *want.confidence()));
    }
    if (want.hasTexture()) {
      EXPECT_TRUE(sameBits(*got.texture(), *want.texture()));
    }
  }

  static std::shared_ptr<const CameraModel> camera_;
  static std::unique_ptr<DepthPatch> patch_;
  fs::path dir_;
};

std::shared_ptr<const CameraModel> GspRoundTrip::camera_;
std::unique_ptr<DepthPatch> GspRoundTrip::patch_;

TEST_F(GspRoundTrip, Float32RawAndZstdAreExact) {
  const std::size_t plane = patch_->depth().bytes();
  for (const bool compress : {false, true}) {
    SCOPED_TRACE(compress ? "zstd" : "raw");
    const GspOptions options{.compress = compress};
    const EncodedPatch encoded = encodePatch(*patch_, options);
    ASSERT_EQ(encoded.channels.size(), 3u);
    const DepthPatch wire = decodePatch(encoded.header, spans(encoded), "wire message");
    EXPECT_TRUE(sameBits(wire.depth(), patch_->depth()));
    expectSameExceptDepth(wire, *patch_);

    const fs::path path = dir_ / (compress ? "f32_zstd.gsp" : "f32_raw.gsp");
    writePatchFile(path, *patch_, options);
    const DepthPatch file = readPatchFile(path);
    EXPECT_TRUE(sameBits(file.depth(), patch_->depth()));
    expectSameExceptDepth(file, *patch_);

    const std::uintmax_t size = fs::file_size(path);
    if (compress) {
      // The depth is two smooth surfaces and a NaN border: it must shrink well.
      EXPECT_LT(encoded.channels[0].size(), plane / 2);
      EXPECT_LT(size, 3 * plane);
    } else {
      EXPECT_EQ(size, kGspPreambleBytes + encoded.header.size() + 3 * plane);
    }
  }
}

TEST_F(GspRoundTrip, U16RawAndZstdMatchTheU16Encoding) {
  const DepthU16 reference = encodeDepthU16(patch_->depth());
  const Grid<float> want = decodeDepthU16(reference);
  for (const bool compress : {false, true}) {
    SCOPED_TRACE(compress ? "zstd" : "raw");
    const GspOptions options{.depth = GspOptions::Depth::U16, .compress = compress};
    const fs::path path = dir_ / (compress ? "u16_zstd.gsp" : "u16_raw.gsp");
    writePatchFile(path, *patch_, options);
    const DepthPatch file = readPatchFile(path);
    EXPECT_TRUE(sameBits(file.depth(), want));  // scale and offset survive the header exactly
    expectSameExceptDepth(file, *patch_);
    EXPECT_EQ(file.validCount(), patch_->validCount());

    const EncodedPatch encoded = encodePatch(*patch_, options);
    const auto header = nlohmann::json::parse(encoded.header);
    EXPECT_EQ(header["channels"][0]["dtype"], "u16");
    EXPECT_EQ(header["channels"][0]["scale"].get<double>(), reference.scale);
    EXPECT_EQ(header["channels"][0]["offset"].get<double>(), reference.offset);
    if (!compress) {
      EXPECT_EQ(encoded.channels[0].size(), patch_->depth().size() * 2);
    }
  }
}

TEST_F(GspRoundTrip, U16WithAGivenScale) {
  const GspOptions options{.depth = GspOptions::Depth::U16, .u16_scale = 0.002};
  const EncodedPatch encoded = encodePatch(*patch_, options);
  const DepthPatch wire = decodePatch(encoded.header, spans(encoded), "wire message");
  for (std::size_t i = 0; i < wire.depth().size(); ++i) {
    const float d = patch_->depth()[i];
    if (std::isnan(d)) {
      EXPECT_TRUE(std::isnan(wire.depth()[i]));
      continue;
    }
    EXPECT_LE(std::abs(wire.depth()[i] - d), (0.001 + 0x1p-24 * d) * (1 + 0x1p-20));
  }
  // 1 um steps cover 65.5 mm, less than the scene's 90 mm depth range.
  EXPECT_THROW(encodePatch(*patch_, {.depth = GspOptions::Depth::U16, .u16_scale = 0.001}), Error);
}

TEST_F(GspRoundTrip, HeaderIsTheDocumentedJson) {
  const EncodedPatch encoded = encodePatch(*patch_);
  const auto header = nlohmann::json::parse(encoded.header);
  EXPECT_EQ(header["format"], "gsp");
  EXPECT_EQ(header["version"], 1);
  EXPECT_EQ(header["width"], 320);
  EXPECT_EQ(header["height"], 256);
  EXPECT_EQ(header["units"], "mm");
  EXPECT_EQ(header["valid_count"], patch_->validCount());
  EXPECT_EQ(header["camera"]["distortion"].size(), 5u);
  EXPECT_EQ(header["pose"]["rotation"].size(), 9u);
  ASSERT_EQ(header["channels"].size(), 3u);
  const char* names[] = {"depth", "confidence", "texture"};
  for (int i = 0; i < 3; ++i) {
    const auto& channel = header["channels"][i];
    EXPECT_EQ(channel["name"], names[i]);
    EXPECT_EQ(channel["dtype"], "f32");
    EXPECT_EQ(channel["raw_bytes"], 320u * 256u * 4u);
    EXPECT_EQ(channel["bytes"], encoded.channels[i].size());
    EXPECT_EQ(channel["crc32"].get<std::string>().size(), 8u);
  }
}

TEST_F(GspRoundTrip, DepthOnlyPatchAndOverwritingAFile) {
  DepthPatch bare(camera_, Grid<float>(patch_->depth()));
  const fs::path path = dir_ / "bare.gsp";
  writePatchFile(path, *patch_);
  writePatchFile(path, bare);  // replaces the first
  const DepthPatch file = readPatchFile(path);
  EXPECT_FALSE(file.hasConfidence());
  EXPECT_FALSE(file.hasTexture());
  EXPECT_TRUE(sameBits(file.depth(), patch_->depth()));
  for (const auto& entry : fs::directory_iterator(dir_))  // no temporary file left behind
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST_F(GspRoundTrip, EncoderRefusesWhatTheDecoderWouldReject) {
  DepthPatch bad(camera_, Grid<float>(patch_->depth()));
  bad.depth()(5, 5) = std::numeric_limits<float>::infinity();
  EXPECT_THROW(encodePatch(bad), Error);
  DepthPatch pose(camera_, Grid<float>(patch_->depth()));
  Pose scaled;
  scaled.rotation *= 2;
  pose.setPose(scaled);
  EXPECT_THROW(encodePatch(pose), Error);
  DepthPatch pattern(camera_, Grid<float>(patch_->depth()));
  pattern.metadata().pattern = "\xff\xfe";
  EXPECT_THROW(encodePatch(pattern), Error);
  EXPECT_THROW(encodePatch(*patch_, {.zstd_level = 1000}), Error);
  EXPECT_THROW(encodePatch(*patch_, {.depth = GspOptions::Depth::U16, .u16_scale = -1}), Error);
}

// The checksum is zlib's CRC-32 (docs/formats.md), whatever computes it: the check value, no bytes,
// and lengths and alignments that take a vectorised library through its head, body and tail, each
// against the bitwise definition (reflected 0xEDB88320, initial value and final XOR 0xFFFFFFFF).
TEST(Checksum, IsZlibsCrc32) {
  EXPECT_EQ(crc32("123456789", 9), 0xcbf43926u);
  EXPECT_EQ(crc32(nullptr, 0), 0u);
  const auto bitwise = [](const std::uint8_t* p, std::size_t n) {
    std::uint32_t crc = 0xffffffffu;
    for (std::size_t i = 0; i < n; ++i) {
      crc ^= p[i];
      for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
  };
  std::vector<std::uint8_t> bytes(70000);
  std::uint32_t state = 12345;
  for (std::uint8_t& b : bytes) b = std::uint8_t((state = state * 1664525u + 1013904223u) >> 24);
  for (const std::size_t offset : {0, 1, 3, 15})
    for (const std::size_t size : {1, 15, 16, 63, 64, 255, 4096, 65537})
      EXPECT_EQ(crc32(bytes.data() + offset, size), bitwise(bytes.data() + offset, size))
          << "offset " << offset << ", " << size << " bytes";
}

}  // namespace
}  // namespace gridscan

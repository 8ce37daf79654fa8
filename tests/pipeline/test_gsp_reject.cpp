// .gsp decoding of damaged and hostile input: every truncation and every bit flip of a small file,
// and headers that lie. Each must give gridscan::Error, never a crash or a wrong patch.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "pipeline/core/error.h"
#include "pipeline/io/checksum.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/gsp_format.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;
using nlohmann::ordered_json;

const CameraIntrinsics kSmallCamera{16, 12, 20, 20, 7.5, 5.5, {}};

DepthPatch smallPatch(const CameraIntrinsics& intrinsics = kSmallCamera) {
  DepthPatch patch(CameraModel::shared(intrinsics));
  Grid<float> confidence(patch.width(), patch.height());
  Grid<float> texture(patch.width(), patch.height());
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      const bool hole = (u + 2 * v) % 7 == 0;
      // Steps of 4 pixels, so that even this small patch compresses.
      patch.depth()(u, v) =
          hole ? std::numeric_limits<float>::quiet_NaN() : 400.0f + u / 4 - 0.5f * v;
      confidence(u, v) = hole ? 0.0f : 0.5f + 0.01f * u;
      texture(u, v) = 0.25f + 0.02f * v;
    }
  patch.setConfidence(std::move(confidence));
  patch.setTexture(std::move(texture));
  patch.setPose(Pose::fromAxisAngle({0.2, 0.1, -0.3}, {1, 2, 3}));
  patch.metadata() = {11, 22, 3, 1'700'000'000'000'000'000ll, 2500.0, "test pattern"};
  return patch;
}

// The file layout, written independently of gsp_file.cpp.
Bytes fileOf(const std::string& header, const std::vector<Bytes>& channels) {
  Bytes file = {'G', 'S', 'P', 'T'};
  auto u32 = [&](std::uint32_t value) {
    for (int i = 0; i < 4; ++i) file.push_back(std::uint8_t(value >> (8 * i)));
  };
  u32(std::uint32_t(header.size()));
  u32(crc32(header.data(), header.size()));
  file.insert(file.end(), header.begin(), header.end());
  for (const Bytes& channel : channels) file.insert(file.end(), channel.begin(), channel.end());
  return file;
}

Bytes fileOf(const EncodedPatch& encoded) {
  return fileOf(encoded.header, encoded.channels);
}

std::string edited(const std::string& header, const std::function<void(ordered_json&)>& edit) {
  ordered_json json = ordered_json::parse(header);
  edit(json);
  return json.dump();
}

bool sameBits(const Grid<float>* a, const Grid<float>* b) {
  if (!a || !b) return a == b;
  return a->width() == b->width() && a->height() == b->height() &&
         std::memcmp(a->data(), b->data(), a->bytes()) == 0;
}

bool samePatch(const DepthPatch& a, const DepthPatch& b) {
  return a.camera().intrinsics() == b.camera().intrinsics() && sameBits(&a.depth(), &b.depth()) &&
         sameBits(a.confidence(), b.confidence()) && sameBits(a.texture(), b.texture()) &&
         a.pose().rotation == b.pose().rotation && a.pose().translation == b.pose().translation &&
         a.metadata() == b.metadata();
}

// The Error's message, or "" (and a test failure) when `read` does not throw gridscan::Error.
std::string errorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-gridscan exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "did not throw";
  return "";
}

std::string bufferError(const Bytes& file) {
  return errorOf([&] { readPatchBuffer(file, "test.gsp"); });
}

std::string headerError(const EncodedPatch& encoded,
                        const std::function<void(ordered_json&)>& edit) {
  return bufferError(fileOf(edited(encoded.header, edit), encoded.channels));
}

class GspReject : public ::testing::Test {
 protected:
  DepthPatch patch = smallPatch();
  EncodedPatch raw = encodePatch(patch, {.compress = false});
  EncodedPatch zstd = encodePatch(patch, {.depth = GspOptions::Depth::U16});
};

TEST_F(GspReject, TheUntouchedFilesDecode) {
  EXPECT_TRUE(samePatch(readPatchBuffer(fileOf(raw), "raw"), patch));
  const nlohmann::json header = nlohmann::json::parse(zstd.header);
  EXPECT_EQ(header["channels"][0]["encoding"], "zstd");  // the rejection tests cover zstd frames
}

TEST_F(GspReject, EveryTruncationThrows) {
  for (const EncodedPatch* encoded : {&raw, &zstd}) {
    const Bytes file = fileOf(*encoded);
    for (std::size_t size = 0; size < file.size(); ++size) {
      SCOPED_TRACE("truncated to " + std::to_string(size) + " of " + std::to_string(file.size()));
      const Bytes cut(file.begin(), file.begin() + std::ptrdiff_t(size));
      EXPECT_FALSE(bufferError(cut).empty());
    }
  }
}

TEST_F(GspReject, EveryByteFlipThrowsOrChangesNothing) {
  for (const EncodedPatch* encoded : {&raw, &zstd}) {
    const Bytes file = fileOf(*encoded);
    const DepthPatch want = readPatchBuffer(file, "untouched");
    std::size_t accepted = 0;
    // One flipped bit per byte, its position rotating so the file sees every bit position.
    for (std::size_t at = 0; at < file.size(); ++at) {
      Bytes flipped = file;
      flipped[at] ^= std::uint8_t(1u << (at % 8));
      try {
        const DepthPatch got = readPatchBuffer(flipped, "flipped");
        ++accepted;
        EXPECT_TRUE(samePatch(got, want)) << "byte " << at;
      } catch (const Error&) {
      }
    }
    // The header and every payload carry a crc32, which catches every single-bit error.
    EXPECT_EQ(accepted, 0u);
  }
}

// The wire has no header crc, so a damaged header reaches the JSON reader: it must throw
// gridscan::Error (never another exception) or decode to some patch.
TEST_F(GspReject, WireHeaderBitFlipsThrowOnlyGridscanErrors) {
  const std::vector<std::span<const std::uint8_t>> channels(raw.channels.begin(),
                                                            raw.channels.end());
  std::size_t decoded = 0;
  for (std::size_t at = 0; at < raw.header.size(); ++at) {
    std::string header = raw.header;
    header[at] = char(header[at] ^ (1 << (at % 8)));
    try {
      decodePatch(header, channels, "wire message");
      ++decoded;
    } catch (const Error&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "byte " << at << ": " << e.what();
    }
  }
  EXPECT_LT(decoded, raw.header.size() / 4);  // mostly in the pattern text and the numbers
}

TEST_F(GspReject, PreambleErrors) {
  Bytes file = fileOf(raw);
  Bytes magic = file;
  magic[3] = 'X';
  EXPECT_CONTAINS(bufferError(magic), "GSPT");
  for (const std::uint32_t length : {0u, 0xFFFFFFFFu, (1u << 20) + 1, std::uint32_t(file.size())}) {
    Bytes bad = file;
    for (int i = 0; i < 4; ++i) bad[4 + i] = std::uint8_t(length >> (8 * i));
    EXPECT_CONTAINS(bufferError(bad), "header length");
  }
  file.push_back(0);
  EXPECT_CONTAINS(bufferError(file), "trailing");
}

TEST_F(GspReject, WrongFormatOrVersion) {
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["version"] = 2; }), "version 2");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["version"] = "1"; }), "version");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["format"] = "ply"; }), "format");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["units"] = "m"; }), "units");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["extra"] = 1; }), "extra");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h.erase("pose"); }), "pose");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["metadata"]["view"] = -1; }), "metadata.view");
  EXPECT_CONTAINS(bufferError(fileOf("[1, 2]", raw.channels)), "object");
  EXPECT_CONTAINS(bufferError(fileOf("{\"format\": \"gsp\"", raw.channels)), "JSON");
  EXPECT_CONTAINS(bufferError(fileOf(std::string(20, '[') + std::string(20, ']'), raw.channels)),
                  "nests deeper");
  std::string twice = raw.header;
  twice.insert(1, "\"format\":\"gsp\",");
  EXPECT_CONTAINS(bufferError(fileOf(twice, raw.channels)), "twice");
}

TEST_F(GspReject, HugeDimensionsInATinyFileThrowBeforeAllocating) {
  auto resize = [](int width, int height, bool channels) {
    return [=](ordered_json& h) {
      h["width"] = h["camera"]["width"] = width;
      h["height"] = h["camera"]["height"] = height;
      h["camera"]["cx"] = width / 2.0;
      h["camera"]["cy"] = height / 2.0;
      if (channels)  // claim payloads that agree with the size, so only the file size is wrong
        for (auto& c : h["channels"]) c["bytes"] = c["raw_bytes"] = 4ull * width * height;
    };
  };
  EXPECT_CONTAINS(headerError(raw, resize(100000, 100000, false)), "width");
  EXPECT_CONTAINS(headerError(raw, resize(32768, 32768, false)), "raw_bytes");
  EXPECT_CONTAINS(headerError(raw, resize(32768, 32768, true)), "truncated");
}

TEST_F(GspReject, CameraMustMatchThePatch) {
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["camera"]["width"] = 17; }), "camera");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["camera"]["fx"] = -20; }), "focal");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["camera"]["distortion"].push_back(0); }),
                  "camera.distortion");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["pose"]["rotation"][0] = 2; }), "pose.rotation");
}

TEST_F(GspReject, ChannelListErrors) {
  auto channel = [](int i, const char* key, ordered_json value) {
    return [=](ordered_json& h) { h["channels"][i][key] = value; };
  };
  EXPECT_CONTAINS(headerError(raw, channel(0, "dtype", "f64")), "channels[0].dtype");
  EXPECT_CONTAINS(headerError(raw, channel(1, "dtype", "u16")), "channels[1].dtype");
  EXPECT_CONTAINS(headerError(raw, channel(0, "encoding", "lz4")), "encoding");
  EXPECT_CONTAINS(headerError(raw, channel(2, "name", "depth")), "twice");
  EXPECT_CONTAINS(headerError(raw, channel(2, "name", "normals")), "name");
  EXPECT_CONTAINS(headerError(raw, channel(0, "name", "texture")), "twice");
  EXPECT_CONTAINS(headerError(raw, channel(0, "crc32", "1234567")), "crc32");
  EXPECT_CONTAINS(headerError(raw, channel(0, "crc32", "-1234567")), "crc32");
  EXPECT_CONTAINS(headerError(raw, channel(0, "crc32", 305419896)), "crc32");
  EXPECT_CONTAINS(headerError(raw, channel(0, "bytes", 767)), "bytes");
  EXPECT_CONTAINS(headerError(raw, channel(0, "raw_bytes", 767)), "raw_bytes");
  EXPECT_CONTAINS(headerError(raw, channel(0, "scale", 1.0)), "channels[0].scale");
  EXPECT_CONTAINS(headerError(zstd, channel(0, "scale", 0.0)), "scale");
  EXPECT_CONTAINS(headerError(zstd, channel(0, "scale", 1e304)), "offset + 65535 * scale");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["valid_count"] = 1; }), "valid_count");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["channels"] = ordered_json::array(); }),
                  "no depth channel");
  EXPECT_CONTAINS(headerError(raw, [](auto& h) { h["channels"].erase(0); }), "no depth channel");
}

TEST_F(GspReject, PayloadErrors) {
  // A raw depth payload holding +inf, with a correct checksum.
  {
    std::vector<Bytes> channels = raw.channels;
    const float inf = std::numeric_limits<float>::infinity();
    std::memcpy(channels[0].data() + 4 * 20, &inf, 4);
    const std::string crc = [&] {
      char text[9];
      std::snprintf(text, sizeof text, "%08x", crc32(channels[0].data(), channels[0].size()));
      return std::string(text);
    }();
    const std::string header =
        edited(raw.header, [&](auto& h) { h["channels"][0]["crc32"] = crc; });
    EXPECT_CONTAINS(bufferError(fileOf(header, channels)), "infinite");
  }
  auto withDepthPayload = [&](const EncodedPatch& into, const Bytes& payload) {
    std::vector<Bytes> channels = into.channels;
    channels[0] = payload;
    char crc[9];
    std::snprintf(crc, sizeof crc, "%08x", crc32(payload.data(), payload.size()));
    const std::string header = edited(into.header, [&](auto& h) {
      h["channels"][0]["bytes"] = payload.size();
      h["channels"][0]["crc32"] = crc;
    });
    return fileOf(header, channels);
  };
  // Two zstd frames, the first of the right size.
  Bytes twice = zstd.channels[0];
  twice.insert(twice.end(), zstd.channels[0].begin(), zstd.channels[0].end());
  EXPECT_CONTAINS(bufferError(withDepthPayload(zstd, twice)), "one zstd frame");
  // A frame of a smaller patch: its declared content size is wrong.
  CameraIntrinsics shorter = kSmallCamera;
  shorter.height = 11;
  const EncodedPatch small = encodePatch(smallPatch(shorter), {.depth = GspOptions::Depth::U16});
  EXPECT_CONTAINS(bufferError(withDepthPayload(zstd, small.channels[0])), "content size");
  // Garbage that is not a zstd frame at all.
  EXPECT_CONTAINS(bufferError(withDepthPayload(zstd, Bytes(40, 0xAB))), "zstd");
}

TEST_F(GspReject, WireMessages) {
  std::vector<std::span<const std::uint8_t>> channels(raw.channels.begin(), raw.channels.end());
  EXPECT_TRUE(samePatch(decodePatch(raw.header, channels, "wire message"), patch));
  channels.pop_back();
  const std::string message = errorOf([&] { decodePatch(raw.header, channels, "wire message"); });
  EXPECT_CONTAINS(message, "wire message");
  EXPECT_CONTAINS(message, "channels");
  EXPECT_CONTAINS(errorOf([&] { decodePatch(raw.header + std::string(1, '\0'), channels, "w"); }),
                  "NUL");
}

TEST_F(GspReject, FileErrorsNameThePath) {
  const fs::path dir = testing::freshTestDir();
  const Bytes file = fileOf(raw);
  for (const std::size_t size :
       {std::size_t(0), std::size_t(7), std::size_t(12), std::size_t(100), file.size() - 1}) {
    const fs::path path = dir / ("cut" + std::to_string(size) + ".gsp");
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(file.data()), std::streamsize(size));
    EXPECT_CONTAINS(errorOf([&] { readPatchFile(path); }), path.string());
  }
  const fs::path whole = dir / "whole.gsp";
  std::ofstream(whole, std::ios::binary)
      .write(reinterpret_cast<const char*>(file.data()), std::streamsize(file.size()));
  EXPECT_TRUE(samePatch(readPatchFile(whole), patch));
  EXPECT_CONTAINS(errorOf([&] { readPatchFile(dir / "missing.gsp"); }), "missing.gsp");
  EXPECT_CONTAINS(errorOf([&] { readPatchFile(dir); }), "directory");
  EXPECT_CONTAINS(errorOf([&] { writePatchFile(dir / "no" / "such" / "dir.gsp", patch); }),
                  "dir.gsp");
}

}  // namespace
}  // namespace gridscan

// Frame-set directories: round trips at 8 and 12 bits, atomic replacement, and a clear error naming
// the file for each kind of broken set.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/decode/frame_set.h"
#include "pipeline/io/checksum.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/frame_set_file.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr int kWidth = 23;  // odd, so rows are not a multiple of anything
constexpr int kHeight = 17;

// A deterministic frame set of the default het sequence (12 patterns) with every sample pattern
// distinct per frame, at `bits` (8 or 12).
FrameSet makeSet(int bits, std::uint32_t salt = 0) {
  FrameSet set;
  set.sequence = PatternSequence::parse("het:steps=4;periods=20,22,24");
  set.bit_depth = bits;
  set.metadata.patch_id = 7;
  set.metadata.scan_id = 3;
  set.metadata.view = 2;
  set.metadata.timestamp_ns = -1234567890123;
  set.metadata.exposure_us = 2500.5;
  const std::uint32_t max = (1u << bits) - 1;
  std::uint32_t x = 12345 + salt;
  auto next = [&] {
    x = x * 1664525u + 1013904223u;
    return x >> 8;
  };
  for (int k = 0; k < set.sequence.count(); ++k) {
    if (bits == 8) {
      Image8 image(kWidth, kHeight);
      for (std::size_t i = 0; i < image.size(); ++i) image[i] = std::uint8_t(next() % (max + 1));
      image[0] = 0, image[1] = std::uint8_t(max);
      set.frames.emplace_back(std::move(image));
    } else {
      Image16 image(kWidth, kHeight);
      for (std::size_t i = 0; i < image.size(); ++i) image[i] = std::uint16_t(next() % (max + 1));
      image[0] = 0, image[1] = std::uint16_t(max);
      set.frames.emplace_back(std::move(image));
    }
  }
  return set;
}

void expectSameFrames(const FrameSet& a, const FrameSet& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t k = 0; k < a.frames.size(); ++k) {
    ASSERT_EQ(a.frames[k].index(), b.frames[k].index()) << "frame " << k;
    std::visit(
        [&](const auto& image) {
          using G = std::decay_t<decltype(image)>;
          const G& other = std::get<G>(b.frames[k]);
          ASSERT_EQ(image.width(), other.width());
          ASSERT_EQ(image.height(), other.height());
          for (std::size_t i = 0; i < image.size(); ++i)
            ASSERT_EQ(image[i], other[i]) << "frame " << k << " sample " << i;
        },
        a.frames[k]);
  }
}

class FrameSetFile : public ::testing::Test {
 protected:
  void SetUp() override {
    root = testing::freshTestDir();
    dir = root / "set";
  }

  ordered_json readJson() const {
    std::ifstream in(dir / "frames.json");
    return ordered_json::parse(in);
  }
  void writeJson(const ordered_json& j) const { std::ofstream(dir / "frames.json") << j.dump(2); }
  void editJson(const std::function<void(ordered_json&)>& edit) const {
    ordered_json j = readJson();
    edit(j);
    writeJson(j);
  }

  // readFrameSet(dir) must throw an Error whose message holds `file` and `part`.
  void expectError(const std::string& file, const std::string& part) const {
    try {
      readFrameSet(dir);
      ADD_FAILURE() << "no error; expected one naming " << file << " with \"" << part << "\"";
    } catch (const Error& e) {
      EXPECT_CONTAINS(e.what(), file);
      EXPECT_CONTAINS(e.what(), part);
    }
  }

  // Names of the entries in `root` other than the set itself (temporary directories left behind).
  std::vector<std::string> strays() const {
    std::vector<std::string> out;
    for (const auto& entry : fs::directory_iterator(root))
      if (entry.path().filename() != "set") out.push_back(entry.path().filename().string());
    return out;
  }

  fs::path root;
  fs::path dir;
};

TEST_F(FrameSetFile, RoundTrip8Bit) {
  const FrameSet set = makeSet(8);
  writeFrameSet(dir, set);
  EXPECT_TRUE(fs::is_regular_file(dir / "frames.json"));
  const cv::Mat png = cv::imread((dir / "frame_00.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(png.type(), CV_8UC1);
  EXPECT_TRUE(fs::is_regular_file(dir / "frame_11.png"));
  EXPECT_TRUE(strays().empty());

  const FrameSet back = readFrameSet(dir);
  EXPECT_EQ(back.sequence, set.sequence);
  EXPECT_EQ(back.bit_depth, 8);
  EXPECT_EQ(back.width(), kWidth);
  EXPECT_EQ(back.height(), kHeight);
  PatchMetadata expected = set.metadata;
  expected.pattern = set.sequence.text();  // an empty pattern is written as the sequence
  EXPECT_EQ(back.metadata, expected);
  expectSameFrames(set, back);

  const ordered_json j = readJson();
  EXPECT_EQ(j["format"], "gridscan-frames");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["frames"].size(), 12u);
  EXPECT_EQ(j["frames"][3]["file"], "frame_03.png");
  EXPECT_EQ(j["frames"][3]["pattern"], 3);
  const Image8& frame3 = std::get<Image8>(set.frames[3]);
  char crc[9];
  std::snprintf(crc, sizeof crc, "%08x", crc32(frame3.data(), frame3.bytes()));
  EXPECT_EQ(j["frames"][3]["crc32"], crc);
}

TEST_F(FrameSetFile, RoundTrip12Bit) {
  FrameSet set = makeSet(12);
  set.metadata.pattern = "het";  // the same sequence in short form
  writeFrameSet(dir / "", set);  // a trailing slash names the same directory
  const cv::Mat png = cv::imread((dir / "frame_05.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(png.type(), CV_16UC1);
  const FrameSet back = readFrameSet(dir);
  EXPECT_EQ(back.bit_depth, 12);
  EXPECT_EQ(back.metadata.pattern, set.sequence.text());
  expectSameFrames(set, back);
  EXPECT_EQ(std::get<Image16>(back.frames[0])[1], 4095);
}

TEST_F(FrameSetFile, OverwritesAFrameSetAsAWhole) {
  writeFrameSet(dir, makeSet(8));
  std::ofstream(dir / "note.txt") << "old";
  const FrameSet second = makeSet(12, 99);
  writeFrameSet(dir, second);
  expectSameFrames(second, readFrameSet(dir));
  EXPECT_FALSE(fs::exists(dir / "note.txt"));
  EXPECT_TRUE(strays().empty());
  // An empty directory may be written into, too.
  fs::create_directories(root / "empty");
  writeFrameSet(root / "empty", second);
  expectSameFrames(second, readFrameSet(root / "empty"));
}

TEST_F(FrameSetFile, FailedOverwriteLeavesTheOriginal) {
  const FrameSet original = makeSet(8);
  writeFrameSet(dir, original);
  FrameSet broken = makeSet(8, 5);
  broken.frames.pop_back();  // 11 frames for 12 patterns
  EXPECT_THROW(writeFrameSet(dir, broken), Error);
  broken = makeSet(12, 5);
  std::get<Image16>(broken.frames[4])[10] = 4096;  // above 12 bits
  EXPECT_THROW(writeFrameSet(dir, broken), Error);
  broken = makeSet(8, 5);
  broken.metadata.pattern = "nt";  // not the sequence
  EXPECT_THROW(writeFrameSet(dir, broken), Error);
  expectSameFrames(original, readFrameSet(dir));
  EXPECT_TRUE(strays().empty());
}

TEST_F(FrameSetFile, ExtraFilesAppearWithTheFramesOrNotAtAll) {
  const FrameSet original = makeSet(8);
  writeFrameSet(dir, original);
  const FrameSet second = makeSet(8, 9);
  EXPECT_THROW(writeFrameSet(dir, second,
                             [](const fs::path& staging) {
                               writeFileAtomically(staging / "truth.txt", "half");
                               throw Error("the truth failed");
                             }),
               Error);
  expectSameFrames(original, readFrameSet(dir));
  EXPECT_FALSE(fs::exists(dir / "truth.txt"));
  EXPECT_TRUE(strays().empty());

  writeFrameSet(dir, second,
                [](const fs::path& staging) { writeFileAtomically(staging / "truth.txt", "all"); });
  expectSameFrames(second, readFrameSet(dir));
  EXPECT_EQ(readFile(dir / "truth.txt"), "all");
  EXPECT_TRUE(strays().empty());
}

TEST_F(FrameSetFile, RefusesToReplaceOtherDirectories) {
  fs::create_directories(dir);
  std::ofstream(dir / "precious.txt") << "keep me";
  try {
    writeFrameSet(dir, makeSet(8));
    ADD_FAILURE() << "replaced a directory that is not a frame set";
  } catch (const Error& e) {
    EXPECT_CONTAINS(e.what(), dir.string());
    EXPECT_CONTAINS(e.what(), "not a frame set");
  }
  EXPECT_TRUE(fs::exists(dir / "precious.txt"));
  std::ofstream(root / "file") << "x";
  EXPECT_THROW(writeFrameSet(root / "file", makeSet(8)), Error);
  EXPECT_TRUE(fs::is_regular_file(root / "file"));
  EXPECT_THROW(writeFrameSet(root / ".", makeSet(8)), Error);
}

TEST_F(FrameSetFile, MissingOrNotADirectory) {
  expectError(dir.string(), "no such frame-set directory");
  std::ofstream(dir) << "x";
  expectError(dir.string(), "not a directory");
  fs::remove(dir);
  fs::create_directories(dir);
  expectError((dir / "frames.json").string(), "missing");
}

TEST_F(FrameSetFile, BrokenFramesJson) {
  writeFrameSet(dir, makeSet(8));
  const std::string json = (dir / "frames.json").string();
  const ordered_json good = readJson();
  auto reset = [&] { writeJson(good); };

  std::ofstream(dir / "frames.json") << "{\"format\": \"gridscan-frames\", ";
  expectError(json, "not valid JSON");
  reset();
  editJson([](ordered_json& j) { j["format"] = "gridscan-rig"; });
  expectError(json, "expected \"gridscan-frames\"");
  reset();
  editJson([](ordered_json& j) { j["version"] = 2; });
  expectError(json, "version 2 is not supported");
  reset();
  editJson([](ordered_json& j) { j.erase("bit_depth"); });
  expectError(json, "field \"bit_depth\": missing");
  reset();
  editJson([](ordered_json& j) { j["colour"] = true; });
  expectError(json, "field \"colour\": unknown field");
  reset();
  editJson([](ordered_json& j) { j["frames"][2]["exposure"] = 1; });
  expectError(json, "field \"frames[2].exposure\": unknown field");
  reset();
  editJson([](ordered_json& j) { j["metadata"].erase("scan_id"); });
  expectError(json, "field \"metadata.scan_id\": missing");
  reset();
  editJson([](ordered_json& j) { j["bit_depth"] = 7; });
  expectError(json, "field \"bit_depth\"");
  reset();
  editJson([](ordered_json& j) { j["sequence"] = "het:periods=18,21,24"; });
  expectError(json, "field \"sequence\"");
  reset();
  editJson([](ordered_json& j) { j["sequence"] = "teapot"; });
  expectError(json, "field \"sequence\"");
  reset();
  editJson([](ordered_json& j) { j["metadata"]["pattern"] = "nt"; });
  expectError(json, "field \"metadata.pattern\"");
  reset();
  editJson([](ordered_json& j) { j["frames"].erase(11); });
  expectError(json, "11 frames listed, but the sequence has 12 patterns");
  reset();
  editJson([](ordered_json& j) { std::swap(j["frames"][1], j["frames"][2]); });
  expectError(json, "field \"frames[1].pattern\": expected 1");
  reset();
  editJson([](ordered_json& j) { j["frames"][4]["file"] = "../frame_04.png"; });
  expectError(json, "not a plain file name");
  reset();
  editJson([](ordered_json& j) { j["frames"][4]["file"] = "frame_03.png"; });
  expectError(json, "listed twice");
  reset();
  editJson([](ordered_json& j) { j["frames"][4]["crc32"] = "xyz"; });
  expectError(json, "field \"frames[4].crc32\": expected 8 hex digits");
  reset();
  editJson([](ordered_json& j) { j["width"] = 24; });
  expectError((dir / "frame_00.png").string(), "24x17");
  reset();
  EXPECT_NO_THROW(readFrameSet(dir));
}

TEST_F(FrameSetFile, BrokenPngs) {
  writeFrameSet(dir, makeSet(8));
  const fs::path png = dir / "frame_06.png";
  const std::string name = png.string();
  const fs::path saved = root / "frame_06.saved";
  fs::copy_file(png, saved);
  auto reset = [&] { fs::copy_file(saved, png, fs::copy_options::overwrite_existing); };

  fs::remove(png);
  expectError(name, "missing");
  reset();
  cv::imwrite(name, cv::Mat(kHeight - 1, kWidth, CV_8UC1, cv::Scalar(9)));
  expectError(name, "the image is 23x16");
  reset();
  cv::imwrite(name, cv::Mat(kHeight, kWidth, CV_16UC1, cv::Scalar(9)));
  expectError(name, "a 16-bit PNG");
  reset();
  cv::imwrite(name, cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(9, 9, 9)));
  expectError(name, "not a grayscale PNG");
  reset();
  std::ofstream(png) << "not an image at all, just text that is long enough to be read";
  expectError(name, "not a PNG file");
  reset();
  fs::resize_file(png, fs::file_size(png) / 2);
  expectError(name, "cannot decode");
  reset();
  {
    // A valid PNG of the right kind whose samples differ from the recorded ones.
    cv::Mat image = cv::imread(name, cv::IMREAD_UNCHANGED);
    image.at<std::uint8_t>(5, 7) ^= 1;
    cv::imwrite(name, image);
  }
  expectError(name, "CRC-32");
  reset();
  EXPECT_NO_THROW(readFrameSet(dir));
}

TEST_F(FrameSetFile, SampleAboveBitDepth) {
  writeFrameSet(dir, makeSet(12));
  const fs::path png = dir / "frame_02.png";
  cv::Mat image = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(image.type(), CV_16UC1);
  image.at<std::uint16_t>(3, 4) = 4096;
  cv::imwrite(png.string(), image);
  // With a matching CRC, so the range check is what fires.
  char crc[9];
  std::snprintf(crc, sizeof crc, "%08x", crc32(image.data, image.total() * 2));
  editJson([&](ordered_json& j) { j["frames"][2]["crc32"] = crc; });
  expectError(png.string(), "pixel (4, 3) is 4096, above the 12-bit maximum 4095");
  // An 8-bit PNG in a 12-bit set.
  cv::imwrite((dir / "frame_03.png").string(), cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(1)));
  editJson([&](ordered_json& j) { j["frames"][2]["crc32"] = "00000000"; });
  expectError((dir / "frame_02.png").string(), "CRC-32");
}

TEST(FrameSet, Validate) {
  FrameSet set = makeSet(8);
  EXPECT_NO_THROW(set.validate("set"));
  EXPECT_EQ(set.width(), kWidth);
  EXPECT_EQ(set.height(), kHeight);
  const FrameSet none;
  EXPECT_EQ(none.width(), 0);

  auto expectInvalid = [](const FrameSet& s, const std::string& part) {
    try {
      s.validate("my set");
      ADD_FAILURE() << "valid; expected \"" << part << "\"";
    } catch (const Error& e) {
      EXPECT_CONTAINS(e.what(), "my set");
      EXPECT_CONTAINS(e.what(), part);
    }
  };
  FrameSet s = makeSet(8);
  s.frames.pop_back();
  expectInvalid(s, "11 frames");
  s = makeSet(8);
  s.bit_depth = 17;
  expectInvalid(s, "bit depth 17");
  s = makeSet(8);
  s.bit_depth = 10;
  expectInvalid(s, "frame 0 is an 8-bit image");
  s = makeSet(8);
  s.frames[5] = Image8(kWidth, kHeight + 1, 0);
  expectInvalid(s, "frame 5 is 23x18");
  s = makeSet(12);
  std::get<Image16>(s.frames[7])(2, 1) = 5000;
  expectInvalid(s, "frame 7: pixel (2, 1) is 5000");
  s = makeSet(12);
  std::get<Image16>(s.frames[11])(kWidth - 1, kHeight - 1) = 4096;  // the last, in a row's tail
  expectInvalid(s, "frame 11: pixel (22, 16) is 4096, above the 12-bit maximum 4095");
  s = makeSet(12);
  std::get<Image16>(s.frames[3])(1, 9) = 4097;
  std::get<Image16>(s.frames[3])(20, 3) = 4098;  // the first in row order is named
  expectInvalid(s, "frame 3: pixel (20, 3) is 4098");
  s = makeSet(12);
  s.bit_depth = 16;
  std::get<Image16>(s.frames[7])(2, 1) = 65535;
  EXPECT_NO_THROW(s.validate("set"));
}

}  // namespace
}  // namespace gridscan

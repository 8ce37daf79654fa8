// Grayscale PNGs: exact round trips at 8 and 16 bits, the header, atomic writes, and a clear error
// (never a crash) for anything that is not the PNG asked for.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/png_image.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;
using testing::errorOf;

// An odd width, so that rows are no multiple of anything.
constexpr int kWidth = 37, kHeight = 11;

// Every sample distinct-ish, with the extremes 0 and the maximum.
template <typename Pixel>
Grid<Pixel> makeImage() {
  Grid<Pixel> image(kWidth, kHeight);
  std::uint32_t x = 7;
  for (std::size_t i = 0; i < image.size(); ++i) {
    x = x * 1664525u + 1013904223u;
    image[i] = Pixel(x >> 8);
  }
  image[0] = 0;
  image[1] = Pixel(~Pixel(0));
  return image;
}

template <typename Pixel>
void expectEqual(const Grid<Pixel>& a, const Grid<Pixel>& b) {
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "sample " << i;
}

std::vector<std::uint8_t> encodedByOpenCv(const cv::Mat& mat) {
  std::vector<std::uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(".png", mat, bytes));
  return bytes;
}

TEST(PngImage, EightBitRoundTripIsExact) {
  const Image8 image = makeImage<std::uint8_t>();
  const std::vector<std::uint8_t> bytes = encodePng(image, "eight");
  const PngHeader header = readPngHeader(bytes, "eight");
  EXPECT_EQ(header.width, std::uint32_t(kWidth));
  EXPECT_EQ(header.height, std::uint32_t(kHeight));
  EXPECT_EQ(header.bit_depth, 8);
  EXPECT_EQ(header.colour_type, 0);
  expectEqual(decodePng8(bytes, "eight"), image);
}

TEST(PngImage, SixteenBitRoundTripIsExact) {
  const Image16 image = makeImage<std::uint16_t>();
  const std::vector<std::uint8_t> bytes = encodePng(image, "sixteen");
  EXPECT_EQ(readPngHeader(bytes, "sixteen").bit_depth, 16);
  expectEqual(decodePng16(bytes, "sixteen"), image);
  // Another reader agrees (PNG stores 16-bit samples big-endian; OpenCV swaps them back).
  const cv::Mat mat = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mat.type(), CV_16UC1);
  EXPECT_EQ(mat.at<std::uint16_t>(0, 1), 65535);
  EXPECT_EQ(mat.at<std::uint16_t>(3, 5), image(5, 3));
}

TEST(PngImage, WritePngIsAtomicAndReadable) {
  const fs::path dir = testing::freshTestDir();
  const Image16 image = makeImage<std::uint16_t>();
  writePng(dir / "a.png", image);
  writePng(dir / "a.png", image);  // over an existing file
  writePng(dir / "b.png", makeImage<std::uint8_t>());
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"a.png", "b.png"}));
  const std::string bytes = readFile(dir / "a.png");
  expectEqual(decodePng16(asBytes(bytes), "a.png"), image);
  EXPECT_CONTAINS(errorOf([&] { writePng(dir / "missing" / "c.png", image); }),
                  (dir / "missing" / "c.png").string() + ": cannot create");
}

TEST(PngImage, DecodeErrorsNameTheProblem) {
  const Image8 image = makeImage<std::uint8_t>();
  const std::vector<std::uint8_t> good = encodePng(image, "good");
  const auto decodeError8 = [](const std::vector<std::uint8_t>& bytes) {
    return errorOf([&] { decodePng8(bytes, "frame.png"); });
  };
  const auto text = [](const std::string& s) {
    return std::vector<std::uint8_t>(s.begin(), s.end());
  };
  EXPECT_EQ(decodeError8(text("not an image at all, just text that is long enough")),
            "frame.png: not a PNG file");
  EXPECT_EQ(decodeError8(std::vector<std::uint8_t>(good.begin(), good.begin() + 20)),
            "frame.png: not a PNG file");
  std::vector<std::uint8_t> bytes = good;
  std::memcpy(bytes.data() + 12, "IHDX", 4);
  EXPECT_EQ(decodeError8(bytes), "frame.png: broken PNG (no IHDR chunk first)");
  EXPECT_EQ(decodeError8(encodedByOpenCv(cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(1, 2, 3)))),
            "frame.png: not a grayscale PNG (colour type 2)");
  EXPECT_EQ(decodeError8(encodePng(makeImage<std::uint16_t>(), "16")),
            "frame.png: a 16-bit PNG, expected an 8-bit grayscale PNG");
  EXPECT_EQ(errorOf([&] { decodePng16(good, "depth.png"); }),
            "depth.png: an 8-bit PNG, expected a 16-bit grayscale PNG");
  bytes.assign(good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2));
  EXPECT_CONTAINS(decodeError8(bytes), "frame.png: cannot decode the PNG");
  // A header that claims a huge image in a few bytes is refused before anything is allocated.
  bytes = good;
  for (const int at : {16, 20}) {
    bytes[std::size_t(at)] = 0, bytes[std::size_t(at) + 1] = 0x01;  // 65536 + the low bytes
    bytes[std::size_t(at) + 2] = 0, bytes[std::size_t(at) + 3] = 0;
  }
  EXPECT_CONTAINS(decodeError8(bytes), "a 65536x65536 image cannot fit in");
}

TEST(PngImage, MutatedBytesThrowOrDecode) {
  // Whatever the bytes, decoding returns an image or throws gridscan::Error; the sanitizers
  // watch for anything worse.
  const std::vector<std::uint8_t> good = encodePng(makeImage<std::uint8_t>(), "good");
  std::uint32_t x = 3;
  const auto next = [&] {
    x = x * 1664525u + 1013904223u;
    return x >> 8;
  };
  int decoded = 0;
  for (int round = 0; round < 300; ++round) {
    std::vector<std::uint8_t> bytes = good;
    bytes[next() % bytes.size()] = std::uint8_t(next());
    if (next() % 4 == 0) bytes.resize(next() % bytes.size());
    try {
      decodePng8(bytes, "mutated");
      ++decoded;
    } catch (const Error&) {
    }
  }
  EXPECT_LT(decoded, 300);
}

}  // namespace
}  // namespace gridscan

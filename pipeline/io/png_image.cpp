#include "pipeline/io/png_image.h"

#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <type_traits>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"

namespace gridscan {
namespace {

template <typename Pixel>
constexpr int kMatType = sizeof(Pixel) == 1 ? CV_8UC1 : CV_16UC1;

std::uint32_t bigEndian32(std::span<const std::uint8_t> bytes, std::size_t at) {
  return std::uint32_t(bytes[at]) << 24 | std::uint32_t(bytes[at + 1]) << 16 |
         std::uint32_t(bytes[at + 2]) << 8 | std::uint32_t(bytes[at + 3]);
}

std::string bitsName(int bits) {
  return (bits == 8 ? "an " : "a ") + std::to_string(bits) + "-bit";
}

template <typename Pixel>
std::vector<std::uint8_t> encode(const Grid<Pixel>& image, const std::string& what) {
  std::vector<std::uint8_t> encoded;
  try {
    const cv::Mat mat(image.height(), image.width(), kMatType<Pixel>,
                      const_cast<Pixel*>(image.data()));
    if (!cv::imencode(".png", mat, encoded, {cv::IMWRITE_PNG_COMPRESSION, 1}))
      throw Error(what + ": OpenCV cannot encode the PNG");
  } catch (const cv::Exception& e) {
    throw Error(what + ": OpenCV cannot encode the PNG: " + e.what());
  }
  return encoded;
}

template <typename Pixel>
Grid<Pixel> decode(std::span<const std::uint8_t> bytes, const std::string& what) {
  constexpr int kBits = 8 * int(sizeof(Pixel));
  const PngHeader header = readPngHeader(bytes, what);
  if (header.colour_type != 0)
    throw Error(what + ": not a grayscale PNG (colour type " + std::to_string(header.colour_type) +
                ")");
  if (header.bit_depth != kBits)
    throw Error(what + ": " + bitsName(header.bit_depth) + " PNG, expected " + bitsName(kBits) +
                " grayscale PNG");
  // Deflate compresses at most 1032:1, so a header claiming more rows (each a filter byte and its
  // samples) than the bytes can hold is a broken file, refused before OpenCV allocates the image.
  const double raw = double(header.height) * (1 + double(header.width) * sizeof(Pixel));
  if (raw > 1032.0 * double(bytes.size()))
    throw Error(what + ": a " + std::to_string(header.width) + "x" + std::to_string(header.height) +
                " image cannot fit in " + std::to_string(bytes.size()) +
                " bytes (truncated or corrupt PNG)");
  cv::Mat mat;
  try {
    const cv::Mat buffer(1, int(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data()));
    mat = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw Error(what + ": cannot decode the PNG: " + e.what());
  }
  if (mat.empty()) throw Error(what + ": cannot decode the PNG (truncated or corrupt)");
  // The header said what this must be; anything else is a decoder surprise, not a crash.
  if (mat.type() != kMatType<Pixel> || std::uint32_t(mat.cols) != header.width ||
      std::uint32_t(mat.rows) != header.height)
    throw Error(what + ": the PNG decodes to an unexpected image (" + std::to_string(mat.cols) +
                "x" + std::to_string(mat.rows) + ", " + std::to_string(mat.channels()) +
                " channels)");
  Grid<Pixel> image(mat.cols, mat.rows);
  for (int v = 0; v < mat.rows; ++v)
    std::memcpy(image.row(v), mat.ptr<Pixel>(v), std::size_t(mat.cols) * sizeof(Pixel));
  return image;
}

}  // namespace

PngHeader readPngHeader(std::span<const std::uint8_t> bytes, const std::string& what) {
  static constexpr std::uint8_t kSignature[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  // The signature, then the IHDR chunk: length 13, type, width, height, bit depth, colour type...
  if (bytes.size() < 33 || std::memcmp(bytes.data(), kSignature, sizeof kSignature) != 0)
    throw Error(what + ": not a PNG file");
  if (bigEndian32(bytes, 8) != 13 || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
    throw Error(what + ": broken PNG (no IHDR chunk first)");
  return {bigEndian32(bytes, 16), bigEndian32(bytes, 20), bytes[24], bytes[25]};
}

std::vector<std::uint8_t> encodePng(const Image8& image, const std::string& what) {
  return encode(image, what);
}

std::vector<std::uint8_t> encodePng(const Image16& image, const std::string& what) {
  return encode(image, what);
}

Image8 decodePng8(std::span<const std::uint8_t> bytes, const std::string& what) {
  return decode<std::uint8_t>(bytes, what);
}

Image16 decodePng16(std::span<const std::uint8_t> bytes, const std::string& what) {
  return decode<std::uint16_t>(bytes, what);
}

void writePng(const std::filesystem::path& path, const Image8& image) {
  writeFileAtomically(path, encodePng(image, path.string()));
}

void writePng(const std::filesystem::path& path, const Image16& image) {
  writeFileAtomically(path, encodePng(image, path.string()));
}

}  // namespace gridscan

// Grayscale PNG images: an Image8 as an 8-bit PNG, an Image16 as a 16-bit one, lossless, through
// OpenCV's imgcodecs (zlib level 1, tuned for speed). Errors are gridscan::Error naming `what`
// (or the path) and the problem.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "pipeline/core/grid.h"

namespace gridscan {

// The PNG's own description of its image, from its IHDR chunk.
struct PngHeader {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  int bit_depth = 0;    // bits per sample: 1, 2, 4, 8 or 16
  int colour_type = 0;  // 0 grayscale, 2 RGB, 3 palette, 4 grayscale + alpha, 6 RGBA
};

// Reads the signature and the IHDR chunk only, so a caller can check the size and kind before
// anything is decoded. Throws when the bytes are not a PNG or the first chunk is not an IHDR.
PngHeader readPngHeader(std::span<const std::uint8_t> bytes, const std::string& what);

// Throws only when OpenCV fails (e.g. out of memory).
std::vector<std::uint8_t> encodePng(const Image8& image, const std::string& what);
std::vector<std::uint8_t> encodePng(const Image16& image, const std::string& what);

// Decodes a grayscale PNG (colour type 0) of 8 bits into an Image8, of 16 bits into an Image16.
// Throws when the bytes are not a PNG, the image is not grayscale or has another bit depth, or
// the data is truncated or corrupt.
Image8 decodePng8(std::span<const std::uint8_t> bytes, const std::string& what);
Image16 decodePng16(std::span<const std::uint8_t> bytes, const std::string& what);

// encodePng, then writeFileAtomically (file_io.h); errors name the path.
void writePng(const std::filesystem::path& path, const Image8& image);
void writePng(const std::filesystem::path& path, const Image16& image);

}  // namespace gridscan

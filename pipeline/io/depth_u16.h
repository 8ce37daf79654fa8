// The compact 16-bit depth encoding, for storage and the wire: depth = offset + code * scale, with
// code 0 meaning "no point" (NaN). Codes 1..65535 represent the finite depths in
// [offset + scale/2, offset + 65535.5 * scale); anything outside is rejected, never clamped.
//
// Error bound. Encoding rounds to the nearest code and decoding computes offset + code * scale in
// double and stores it as float32, so for every finite depth d that encodes:
//   |d - decode(encode(d))| <= (scale/2 + 2^-24 * |d|) * (1 + 2^-20) + 2^-150
// scale/2 is the rounding to a code, 2^-24 * |d| the float32 rounding of the decoded value; the
// factor 1 + 2^-20 covers the double arithmetic and the float32 rounding of the half step, and
// 2^-150 the float32 subnormals. NaN decodes to NaN.
#pragma once

#include <cstdint>
#include <optional>

#include "pipeline/core/grid.h"

namespace gridscan {

struct DepthU16 {
  Grid<std::uint16_t> code;  // 0 = no point
  double scale = 1;          // mm per code step
  double offset = 0;         // mm; code c > 0 decodes to offset + c * scale
};

// The smallest and largest finite depth of a grid.
struct DepthRange {
  float min = 0;
  float max = 0;
};

// The range of the non-NaN depths, or nullopt when every pixel is NaN. Throws gridscan::Error
// naming the pixel when a depth is infinite (a depth is finite or NaN).
std::optional<DepthRange> finiteDepthRange(const Grid<float>& depth);

// Scale and offset chosen from the finite range: min maps to code 1 and max to code 65535, so
// scale = (max - min) / 65534 and offset = min - scale. A constant grid gets
// scale = max(|min|, 1) * 2^-24, and an all-NaN grid scale 1, offset 0.
// Throws gridscan::Error when a depth is infinite.
DepthU16 encodeDepthU16(const Grid<float>& depth);

// With a given scale (positive, finite) and offset (finite, offset + 65535 * scale finite). Throws
// gridscan::Error naming the depth value and pixel when a non-NaN depth is outside the
// representable range.
DepthU16 encodeDepthU16(const Grid<float>& depth, double scale, double offset);

Grid<float> decodeDepthU16(const DepthU16& encoded);

}  // namespace gridscan

// The .gsp patch encoding, the one form of a DepthPatch for files and the wire: a JSON header
// (shape, units, camera, pose, metadata, channel list with sizes and checksums) and one
// little-endian payload per channel, raw or zstd-compressed. docs/formats.md is the specification;
// gsp_file.h puts an encoded patch in a file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/depth_patch.h"
#include "pipeline/core/pose.h"

namespace gridscan {

inline constexpr int kGspVersion = 1;
inline constexpr std::size_t kGspMaxHeaderBytes = 1 << 20;
inline constexpr int kGspMaxDimension = 32768;

struct GspOptions {
  // U16 stores depth in the compact 16-bit encoding (pipeline/io/depth_u16.h), which is lossy
  // within its documented bound.
  enum class Depth { Float32, U16 } depth = Depth::Float32;
  // zstd per channel; a channel that zstd does not make smaller is stored raw.
  bool compress = true;
  int zstd_level = 3;
  // The u16 step in mm, with offset = min depth - scale; 0 picks scale and offset from the depth
  // range (encodeDepthU16).
  double u16_scale = 0;
};

struct EncodedPatch {
  std::string header;                               // JSON
  std::vector<std::vector<std::uint8_t>> channels;  // stored payloads, in header channel order
};

// One entry of the header's channel list.
struct GspChannel {
  enum class Name { Depth, Confidence, Texture } name = Name::Depth;
  enum class Dtype { F32, U16 } dtype = Dtype::F32;
  enum class Encoding { Raw, Zstd } encoding = Encoding::Raw;
  std::uint64_t bytes = 0;      // stored size
  std::uint64_t raw_bytes = 0;  // decoded size: width * height * dtype size
  std::uint32_t crc32 = 0;      // of the stored bytes
  double scale = 0;             // u16 only: depth = offset + code * scale
  double offset = 0;
};

// The channel's name as the header spells it: "depth", "confidence", "texture".
const char* gspChannelName(GspChannel::Name name);

// A parsed and validated header.
struct GspHeader {
  CameraIntrinsics camera;  // validated; its width and height are the patch's
  Pose pose;                // rigid
  PatchMetadata metadata;
  std::uint64_t valid_count = 0;
  std::vector<GspChannel> channels;  // payload order; depth is present, no name twice
};

// Throws gridscan::Error when the patch cannot be stored faithfully: a depth that is infinite,
// a pose that is not rigid, a non-finite exposure, a pattern that is not UTF-8, an unusable option.
EncodedPatch encodePatch(const DepthPatch& patch, const GspOptions& options = {});

// Checks everything the header alone can tell, allocating nothing beyond the header itself.
// Errors are gridscan::Error naming `what` (a file path, "wire message") and the field.
GspHeader parseGspHeader(std::string_view header, std::string_view what);

// Checks every payload's size, checksum and zstd frame before allocating any grid, then decodes
// and checks valid_count. The camera comes from CameraModel::shared, so the patches of one camera
// share one ray table.
DepthPatch decodePatch(const GspHeader& header,
                       const std::vector<std::span<const std::uint8_t>>& channels,
                       std::string_view what);
DepthPatch decodePatch(std::string_view header,
                       const std::vector<std::span<const std::uint8_t>>& channels,
                       std::string_view what);

}  // namespace gridscan

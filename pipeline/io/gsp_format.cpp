#include "pipeline/io/gsp_format.h"

#include <zstd.h>

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <utility>

#include "pipeline/core/camera_model.h"
#include "pipeline/core/error.h"
#include "pipeline/io/checksum.h"
#include "pipeline/io/depth_u16.h"
#include "pipeline/io/model_json.h"

namespace gridscan {

// Payloads are the grids' bytes as they lie in memory.
static_assert(std::endian::native == std::endian::little, "the .gsp payloads are little-endian");

namespace {

using Name = GspChannel::Name;
using Dtype = GspChannel::Dtype;
using Encoding = GspChannel::Encoding;

// The text of each enumerator, indexed by its value.
constexpr std::array<const char*, 3> kNames = {"depth", "confidence", "texture"};
constexpr std::array<const char*, 2> kDtypes = {"f32", "u16"};
constexpr std::array<const char*, 2> kEncodings = {"raw", "zstd"};

}  // namespace

const char* gspChannelName(GspChannel::Name name) {
  return kNames[std::size_t(name)];
}

namespace {

// The enumerator whose text is the string field `key`.
template <typename Enum, std::size_t N>
Enum oneOf(JsonFields& fields, std::string_view key, const std::array<const char*, N>& texts) {
  const std::string value = fields.string(key);
  std::string expected;
  for (std::size_t i = 0; i < N; ++i) {
    if (value == texts[i]) return Enum(i);
    expected += (i ? ", \"" : "\"") + std::string(texts[i]) + "\"";
  }
  fields.fail(key, "expected one of " + expected + ", got \"" + value + "\"");
}

std::size_t dtypeSize(Dtype dtype) {
  return dtype == Dtype::U16 ? 2 : 4;
}

std::string hex32(std::uint32_t value) {
  char text[9];
  std::snprintf(text, sizeof text, "%08x", value);
  return text;
}

// Non-NaN depths; throws when one is infinite, which neither the encoding nor a patch allows.
std::uint64_t countValid(const Grid<float>& depth, const std::string& what) {
  const float* d = depth.data();
  std::uint64_t nan = 0;
  bool inf = false;
  for (std::size_t i = 0, n = depth.size(); i < n; ++i) {
    nan += std::isnan(d[i]);
    inf |= std::isinf(d[i]);
  }
  if (inf) throw Error(what + ": the depth channel holds an infinite value");
  return depth.size() - nan;
}

// Appends one channel's stored payload to `out` and returns its header entry.
Json encodeChannel(EncodedPatch& out, Name name, Dtype dtype, const void* data,
                   std::size_t raw_bytes, const GspOptions& options) {
  std::vector<std::uint8_t> stored;
  bool zstd = false;
  if (options.compress) {
    stored.resize(ZSTD_compressBound(raw_bytes));
    const std::size_t size =
        ZSTD_compress(stored.data(), stored.size(), data, raw_bytes, options.zstd_level);
    if (ZSTD_isError(size))
      throw Error(std::string("gsp encode: zstd failed on channel ") + gspChannelName(name) + ": " +
                  ZSTD_getErrorName(size));
    zstd = size < raw_bytes;
    stored.resize(zstd ? size : 0);
  }
  if (!zstd) {
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    stored.assign(bytes, bytes + raw_bytes);
  }
  Json entry = {{"name", gspChannelName(name)},
                {"dtype", kDtypes[std::size_t(dtype)]},
                {"encoding", kEncodings[std::size_t(zstd ? Encoding::Zstd : Encoding::Raw)]},
                {"bytes", stored.size()},
                {"raw_bytes", raw_bytes},
                {"crc32", hex32(crc32(stored.data(), stored.size()))}};
  out.channels.push_back(std::move(stored));
  return entry;
}

}  // namespace

EncodedPatch encodePatch(const DepthPatch& patch, const GspOptions& options) {
  if (options.compress &&
      (options.zstd_level < ZSTD_minCLevel() || options.zstd_level > ZSTD_maxCLevel()))
    throw Error("gsp encode: zstd_level " + std::to_string(options.zstd_level) + " is outside " +
                std::to_string(ZSTD_minCLevel()) + ".." + std::to_string(ZSTD_maxCLevel()));
  if (!(options.u16_scale >= 0 && std::isfinite(options.u16_scale)))
    throw Error("gsp encode: u16_scale must be 0 (automatic) or a positive finite number");
  if (!patch.pose().isRigid()) throw Error("gsp encode: the patch pose is not a rigid transform");
  if (!std::isfinite(patch.metadata().exposure_us))
    throw Error("gsp encode: metadata.exposure_us is not a finite number");

  const Grid<float>& depth = patch.depth();
  const std::size_t pixels = depth.size();
  EncodedPatch out;
  Json channels = Json::array();
  const std::uint64_t valid_count = countValid(depth, "gsp encode");
  if (options.depth == GspOptions::Depth::U16) {
    DepthU16 u16;
    if (options.u16_scale == 0) {
      u16 = encodeDepthU16(depth);
    } else {
      const std::optional<DepthRange> range = finiteDepthRange(depth);
      u16 = encodeDepthU16(depth, options.u16_scale, range ? range->min - options.u16_scale : 0.0);
    }
    Json entry = encodeChannel(out, Name::Depth, Dtype::U16, u16.code.data(),
                               pixels * sizeof(std::uint16_t), options);
    entry["scale"] = u16.scale;
    entry["offset"] = u16.offset;
    channels.push_back(std::move(entry));
  } else {
    channels.push_back(
        encodeChannel(out, Name::Depth, Dtype::F32, depth.data(), pixels * sizeof(float), options));
  }
  if (const Grid<float>* confidence = patch.confidence())
    channels.push_back(encodeChannel(out, Name::Confidence, Dtype::F32, confidence->data(),
                                     pixels * sizeof(float), options));
  if (const Grid<float>* texture = patch.texture())
    channels.push_back(encodeChannel(out, Name::Texture, Dtype::F32, texture->data(),
                                     pixels * sizeof(float), options));

  const Json header = {{"format", "gsp"},
                       {"version", kGspVersion},
                       {"width", patch.width()},
                       {"height", patch.height()},
                       {"units", "mm"},
                       {"camera", toJson(patch.camera().intrinsics())},
                       {"pose", toJson(patch.pose())},
                       {"metadata", toJson(patch.metadata())},
                       {"valid_count", valid_count},
                       {"channels", std::move(channels)}};
  try {
    out.header = header.dump();
  } catch (const Json::exception&) {
    throw Error("gsp encode: metadata.pattern is not valid UTF-8");
  }
  if (out.header.size() > kGspMaxHeaderBytes)
    throw Error("gsp encode: the header would be " + std::to_string(out.header.size()) +
                " bytes, more than " + std::to_string(kGspMaxHeaderBytes) +
                " (is metadata.pattern that long?)");
  return out;
}

GspHeader parseGspHeader(std::string_view text, std::string_view what_view) {
  const std::string what(what_view);
  if (text.size() > kGspMaxHeaderBytes)
    throw Error(what + ": the header is " + std::to_string(text.size()) + " bytes, more than " +
                std::to_string(kGspMaxHeaderBytes));
  const Json document = parseJson(text, what);
  JsonFields f(document, what, "");
  f.formatVersion("gsp", kGspVersion, kGspVersion);
  const int width = int(f.integer("width", 1, kGspMaxDimension));
  const int height = int(f.integer("height", 1, kGspMaxDimension));
  if (const std::string units = f.string("units"); units != "mm")
    f.fail("units", "expected \"mm\", got \"" + units + "\"");

  GspHeader header;
  header.camera = intrinsicsFromJson(f.object("camera"));
  if (header.camera.width != width || header.camera.height != height)
    f.fail("camera", "the camera is " + std::to_string(header.camera.width) + "x" +
                         std::to_string(header.camera.height) + " but the patch is " +
                         std::to_string(width) + "x" + std::to_string(height));
  header.pose = poseFromJson(f.object("pose"));
  header.metadata = metadataFromJson(f.object("metadata"));
  const std::uint64_t pixels = std::uint64_t(width) * std::uint64_t(height);
  header.valid_count = f.unsignedInteger("valid_count");
  if (header.valid_count > pixels)
    f.fail("valid_count", std::to_string(header.valid_count) + " is more than the " +
                              std::to_string(pixels) + " pixels");

  const Json& list = f.array("channels");
  bool seen[kNames.size()] = {};
  for (std::size_t i = 0; i < list.size(); ++i) {
    JsonFields c(list[i], what, f.path("channels") + "[" + std::to_string(i) + "]");
    GspChannel channel;
    channel.name = oneOf<Name>(c, "name", kNames);
    if (std::exchange(seen[int(channel.name)], true))
      c.fail("name",
             std::string("channel \"") + gspChannelName(channel.name) + "\" is listed twice");
    channel.dtype = oneOf<Dtype>(c, "dtype", kDtypes);
    if (channel.dtype == Dtype::U16 && channel.name != Name::Depth)
      c.fail("dtype", "only the depth channel may be u16");
    channel.encoding = oneOf<Encoding>(c, "encoding", kEncodings);

    channel.bytes = c.unsignedInteger("bytes");
    channel.raw_bytes = c.unsignedInteger("raw_bytes");
    if (channel.raw_bytes != pixels * dtypeSize(channel.dtype))
      c.fail("raw_bytes", std::to_string(channel.raw_bytes) + " is not width * height * " +
                              std::to_string(dtypeSize(channel.dtype)) + " = " +
                              std::to_string(pixels * dtypeSize(channel.dtype)));
    if (channel.encoding == Encoding::Raw && channel.bytes != channel.raw_bytes)
      c.fail("bytes", std::to_string(channel.bytes) + " differs from raw_bytes " +
                          std::to_string(channel.raw_bytes) + " in a raw channel");
    if (channel.encoding == Encoding::Zstd &&
        (channel.bytes == 0 || channel.bytes > ZSTD_compressBound(channel.raw_bytes)))
      c.fail("bytes", std::to_string(channel.bytes) + " is not a possible zstd size for " +
                          std::to_string(channel.raw_bytes) + " bytes");

    const std::string crc = c.string("crc32");
    const auto [end, error] =
        std::from_chars(crc.data(), crc.data() + crc.size(), channel.crc32, 16);
    if (crc.size() != 8 || error != std::errc() || end != crc.data() + crc.size())
      c.fail("crc32", "expected 8 hex digits, got \"" + crc + "\"");

    if (channel.dtype == Dtype::U16) {
      channel.scale = c.number("scale");
      channel.offset = c.number("offset");
      if (channel.scale <= 0) c.fail("scale", "must be positive");
      if (!std::isfinite(channel.offset + 65535.0 * channel.scale))
        c.fail("offset", "offset + 65535 * scale is not finite");
    }
    c.finish();
    header.channels.push_back(channel);
  }
  if (!seen[int(Name::Depth)]) f.fail("channels", "there is no depth channel");
  f.finish();
  return header;
}

namespace {

// The stored bytes of `channel`, checked: size, checksum, and for zstd one frame whose declared
// content size is raw_bytes. Nothing is allocated.
void checkStored(const GspChannel& channel, std::span<const std::uint8_t> stored,
                 const std::string& what) {
  const std::string name = what + ": channel \"" + gspChannelName(channel.name) + "\": ";
  if (stored.size() != channel.bytes)
    throw Error(name + "the header says " + std::to_string(channel.bytes) + " bytes but " +
                std::to_string(stored.size()) + " were given");
  if (const std::uint32_t crc = crc32(stored.data(), stored.size()); crc != channel.crc32)
    throw Error(name + "checksum mismatch: the header says crc32 " + hex32(channel.crc32) +
                ", the bytes give " + hex32(crc));
  if (channel.encoding == Encoding::Zstd) {
    const std::size_t frame = ZSTD_findFrameCompressedSize(stored.data(), stored.size());
    if (ZSTD_isError(frame) || frame != stored.size())
      throw Error(name + "the payload is not exactly one zstd frame");
    const unsigned long long content = ZSTD_getFrameContentSize(stored.data(), stored.size());
    if (content != channel.raw_bytes)
      throw Error(name + "the zstd frame does not declare raw_bytes " +
                  std::to_string(channel.raw_bytes) + " as its content size");
  }
}

template <typename T>
Grid<T> decodeChannel(const GspChannel& channel, std::span<const std::uint8_t> stored, int width,
                      int height, const std::string& what) {
  Grid<T> grid(width, height);
  if (channel.encoding == Encoding::Raw) {
    std::memcpy(grid.data(), stored.data(), grid.bytes());
  } else {
    const std::size_t size =
        ZSTD_decompress(grid.data(), grid.bytes(), stored.data(), stored.size());
    if (ZSTD_isError(size) || size != grid.bytes())
      throw Error(what + ": channel \"" + gspChannelName(channel.name) + "\": zstd decompression " +
                  (ZSTD_isError(size) ? std::string("failed: ") + ZSTD_getErrorName(size)
                                      : "gave " + std::to_string(size) + " bytes, not " +
                                            std::to_string(grid.bytes())));
  }
  return grid;
}

}  // namespace

DepthPatch decodePatch(const GspHeader& header,
                       const std::vector<std::span<const std::uint8_t>>& channels,
                       std::string_view what_view) {
  const std::string what(what_view);
  if (channels.size() != header.channels.size())
    throw Error(what + ": the header lists " + std::to_string(header.channels.size()) +
                " channels but " + std::to_string(channels.size()) + " were given");
  for (std::size_t i = 0; i < channels.size(); ++i)
    checkStored(header.channels[i], channels[i], what);

  const int width = header.camera.width, height = header.camera.height;
  std::optional<Grid<float>> depth, confidence, texture;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const GspChannel& channel = header.channels[i];
    if (channel.dtype == Dtype::U16) {
      const DepthU16 u16{decodeChannel<std::uint16_t>(channel, channels[i], width, height, what),
                         channel.scale, channel.offset};
      depth = decodeDepthU16(u16);
      continue;
    }
    Grid<float> grid = decodeChannel<float>(channel, channels[i], width, height, what);
    (channel.name == Name::Depth        ? depth
     : channel.name == Name::Confidence ? confidence
                                        : texture) = std::move(grid);
  }
  if (const std::uint64_t valid = countValid(*depth, what); valid != header.valid_count)
    throw Error(what + ": field \"valid_count\": the header says " +
                std::to_string(header.valid_count) + " but the depth has " + std::to_string(valid) +
                " points");

  DepthPatch patch(CameraModel::shared(header.camera), std::move(*depth));
  if (confidence) patch.setConfidence(std::move(*confidence));
  if (texture) patch.setTexture(std::move(*texture));
  patch.setPose(header.pose);
  patch.metadata() = header.metadata;
  return patch;
}

DepthPatch decodePatch(std::string_view header,
                       const std::vector<std::span<const std::uint8_t>>& channels,
                       std::string_view what) {
  return decodePatch(parseGspHeader(header, what), channels, what);
}

}  // namespace gridscan

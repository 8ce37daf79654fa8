#include "pipeline/io/gsp_file.h"

#include <array>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/checksum.h"
#include "pipeline/io/file_io.h"

namespace gridscan {
namespace {

constexpr char kMagic[4] = {'G', 'S', 'P', 'T'};

using Preamble = std::array<std::uint8_t, kGspPreambleBytes>;

std::uint32_t readU32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}

void writeU32(std::uint8_t* p, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t(value >> (8 * i));
}

// The header length, after checking the magic and that the header fits in a file of `file_size`.
std::uint32_t headerLength(const Preamble& preamble, std::uint64_t file_size,
                           const std::string& what) {
  if (std::memcmp(preamble.data(), kMagic, sizeof kMagic) != 0)
    throw Error(what + ": not a .gsp file (the first 4 bytes are not \"GSPT\")");
  const std::uint32_t length = readU32(preamble.data() + 4);
  if (length == 0 || length > kGspMaxHeaderBytes)
    throw Error(what + ": header length " + std::to_string(length) + " is outside 1.." +
                std::to_string(kGspMaxHeaderBytes));
  if (kGspPreambleBytes + length > file_size)
    throw Error(what + ": header length " + std::to_string(length) + " runs past the end of the " +
                std::to_string(file_size) + "-byte file");
  return length;
}

// The parsed header, after checking its crc and that its channels fill exactly `payload_bytes`.
GspHeader parseHeader(const Preamble& preamble, std::string_view text, std::uint64_t payload_bytes,
                      const std::string& what) {
  const std::uint32_t want = readU32(preamble.data() + 8);
  if (crc32(text.data(), text.size()) != want)
    throw Error(what + ": header checksum mismatch (the header is damaged)");
  GspHeader header = parseGspHeader(text, what);
  std::uint64_t declared = 0;  // no overflow: each is at most 4 * 32768^2 + zstd's bound
  for (const GspChannel& channel : header.channels) declared += channel.bytes;
  if (declared != payload_bytes)
    throw Error(what + ": the channels declare " + std::to_string(declared) +
                " payload bytes but the file has " + std::to_string(payload_bytes) +
                (declared < payload_bytes ? " (trailing data)" : " (truncated)"));
  return header;
}

// The payloads of `header` as spans into `payload`, which parseHeader sized exactly.
std::vector<std::span<const std::uint8_t>> split(const GspHeader& header,
                                                 std::span<const std::uint8_t> payload) {
  std::vector<std::span<const std::uint8_t>> channels;
  std::size_t at = 0;
  for (const GspChannel& channel : header.channels) {
    channels.push_back(payload.subspan(at, channel.bytes));
    at += channel.bytes;
  }
  return channels;
}

// The checked header of an open file, which is left at its first payload byte.
GspHeader readHeader(InputFile& file, std::uint64_t& payload_bytes,
                     std::string* text_out = nullptr) {
  const std::string& what = file.name();
  if (file.size() < kGspPreambleBytes)
    throw Error(what + ": " + std::to_string(file.size()) + " bytes, too short for a .gsp file");
  Preamble preamble;
  file.read(preamble.data(), preamble.size());
  const std::uint32_t length = headerLength(preamble, file.size(), what);
  std::string text(length, '\0');
  file.read(text.data(), text.size());
  payload_bytes = file.size() - kGspPreambleBytes - length;
  GspHeader header = parseHeader(preamble, text, payload_bytes, what);
  if (text_out) *text_out = std::move(text);
  return header;
}

}  // namespace

void writePatchFile(const std::filesystem::path& path, const DepthPatch& patch,
                    const GspOptions& options) {
  writeEncodedPatchFile(path, encodePatch(patch, options));
}

std::uint64_t encodedPatchFileBytes(const EncodedPatch& encoded) {
  std::uint64_t bytes = kGspPreambleBytes + encoded.header.size();
  for (const std::vector<std::uint8_t>& channel : encoded.channels) bytes += channel.size();
  return bytes;
}

void writeEncodedPatchFile(const std::filesystem::path& path, const EncodedPatch& encoded) {
  Preamble preamble;
  std::memcpy(preamble.data(), kMagic, sizeof kMagic);
  writeU32(preamble.data() + 4, std::uint32_t(encoded.header.size()));
  writeU32(preamble.data() + 8, crc32(encoded.header.data(), encoded.header.size()));
  std::vector<std::span<const std::uint8_t>> parts = {
      preamble,
      {reinterpret_cast<const std::uint8_t*>(encoded.header.data()), encoded.header.size()}};
  for (const std::vector<std::uint8_t>& channel : encoded.channels) parts.emplace_back(channel);
  writeFileAtomically(path, parts);
}

GspHeader readPatchFileHeader(const std::filesystem::path& path) {
  InputFile file(path);
  std::uint64_t payload_bytes = 0;
  return readHeader(file, payload_bytes);
}

EncodedPatch readEncodedPatchFile(const std::filesystem::path& path) {
  InputFile file(path);
  std::uint64_t payload_bytes = 0;
  EncodedPatch encoded;
  const GspHeader header = readHeader(file, payload_bytes, &encoded.header);
  for (const GspChannel& channel : header.channels) {
    encoded.channels.emplace_back(channel.bytes);
    file.read(encoded.channels.back().data(), channel.bytes);
  }
  return encoded;
}

DepthPatch readPatchFile(const std::filesystem::path& path) {
  InputFile file(path);
  const std::string& what = file.name();
  std::uint64_t payload_bytes = 0;
  const GspHeader header = readHeader(file, payload_bytes);
  std::vector<std::uint8_t> payload(payload_bytes);
  file.read(payload.data(), payload.size());
  return decodePatch(header, split(header, payload), what);
}

DepthPatch readPatchBuffer(std::span<const std::uint8_t> bytes, std::string_view what_view) {
  const std::string what(what_view);
  if (bytes.size() < kGspPreambleBytes)
    throw Error(what + ": " + std::to_string(bytes.size()) + " bytes, too short for a .gsp file");
  Preamble preamble;
  std::memcpy(preamble.data(), bytes.data(), preamble.size());
  const std::uint32_t length = headerLength(preamble, bytes.size(), what);
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()) + kGspPreambleBytes,
                              length);
  const std::span<const std::uint8_t> payload = bytes.subspan(kGspPreambleBytes + length);
  const GspHeader header = parseHeader(preamble, text, payload.size(), what);
  return decodePatch(header, split(header, payload), what);
}

}  // namespace gridscan

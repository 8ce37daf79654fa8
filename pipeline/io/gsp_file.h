// .gsp files: one encoded patch (gsp_format.h) behind a 12-byte preamble.
//   bytes 0..3    magic "GSPT"
//   bytes 4..7    header length L, u32 little-endian, 1..1 MiB
//   bytes 8..11   crc32 of the header, u32 little-endian
//   bytes 12..    the header JSON (L bytes), then the channel payloads in header order, nothing
//   after
// docs/formats.md is the specification.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "pipeline/core/depth_patch.h"
#include "pipeline/io/gsp_format.h"

namespace gridscan {

inline constexpr std::size_t kGspPreambleBytes = 12;

// Atomic: a temporary file beside `path`, fsync'ed and renamed over it.
void writePatchFile(const std::filesystem::path& path, const DepthPatch& patch,
                    const GspOptions& options = {});

// The same for a patch already encoded (encodePatch), e.g. one that also goes on the wire.
void writeEncodedPatchFile(const std::filesystem::path& path, const EncodedPatch& encoded);
// The size of that file: the preamble, the header and the payloads.
std::uint64_t encodedPatchFileBytes(const EncodedPatch& encoded);

// Throws gridscan::Error naming the path and what is wrong. Reads the preamble and header first and
// checks that the payload sizes they declare add up to exactly the rest of the file before reading
// (or allocating for) the payloads.
DepthPatch readPatchFile(const std::filesystem::path& path);

// The header alone, checked as readPatchFile checks it (preamble, header checksum, and that the
// channels' sizes add up to exactly the rest of the file), without reading the payloads: what a
// store lists its files by.
GspHeader readPatchFileHeader(const std::filesystem::path& path);

// The file's header and stored payloads as they are, for sending on the wire without decoding;
// checked as readPatchFileHeader checks it. The payloads' own checksums are the reader's to check
// (decodePatch does).
EncodedPatch readEncodedPatchFile(const std::filesystem::path& path);

// The same from a file's bytes in memory; `what` names them in errors.
DepthPatch readPatchBuffer(std::span<const std::uint8_t> file, std::string_view what);

}  // namespace gridscan

// CRC-32 (the zlib/PNG/gzip polynomial), the checksum of the .gsp header and channel payloads.
#pragma once

#include <cstddef>
#include <cstdint>

namespace gridscan {

// CRC-32 of `size` bytes at `data`, as zlib's crc32() computes it (crc32 of no bytes is 0);
// computed by libdeflate.
std::uint32_t crc32(const void* data, std::size_t size);

}  // namespace gridscan

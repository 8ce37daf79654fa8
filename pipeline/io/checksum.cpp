#include "pipeline/io/checksum.h"

#include <zlib.h>

namespace gridscan {

std::uint32_t crc32(const void* data, std::size_t size) {
  // crc32_z takes a size_t length, so payloads over 4 GiB need no chunking.
  return std::uint32_t(::crc32_z(0, static_cast<const Bytef*>(data), size));
}

}  // namespace gridscan

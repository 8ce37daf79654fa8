#include "pipeline/io/checksum.h"

#include <libdeflate.h>

namespace gridscan {

std::uint32_t crc32(const void* data, std::size_t size) {
  // libdeflate's CRC-32 is zlib's, folded with carry-less multiplies where the CPU has them (run
  // time dispatch): ~8 GB/s against zlib 1.2.13's ~2 GB/s, which cost 4 ms of a stream patch's
  // decoding. It takes a size_t length, so payloads over 4 GiB need no chunking.
  return libdeflate_crc32(0, data, size);
}

}  // namespace gridscan

// The pixel formats of camera frames: monochrome, 8 bits in a byte or 12/16 bits in a
// 16-bit word. Names are GenICam PFNC names, as devices, configs and arv-tool spell them.
#pragma once

#include <string_view>

namespace gridscan {

enum class PixelFormat {
  Mono8,
  Mono12,  // unpacked: 12 bits in the low bits of a 16-bit word, as PFNC defines it
  Mono16,
};

std::string_view pixelFormatName(PixelFormat format);
// "Mono8", "Mono12" or "Mono16"; throws gridscan::Error naming `what` for anything else.
PixelFormat parsePixelFormat(std::string_view name, std::string_view what);
// Bytes of one pixel in a frame: 1 for Mono8, 2 otherwise.
int bytesPerPixel(PixelFormat format);

}  // namespace gridscan

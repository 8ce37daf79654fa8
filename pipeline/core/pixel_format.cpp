#include "pipeline/core/pixel_format.h"

#include <string>

#include "pipeline/core/error.h"

namespace gridscan {

std::string_view pixelFormatName(PixelFormat format) {
  switch (format) {
    case PixelFormat::Mono8:
      return "Mono8";
    case PixelFormat::Mono12:
      return "Mono12";
    case PixelFormat::Mono16:
      return "Mono16";
  }
  return "?";
}

PixelFormat parsePixelFormat(std::string_view name, std::string_view what) {
  for (PixelFormat f : {PixelFormat::Mono8, PixelFormat::Mono12, PixelFormat::Mono16})
    if (name == pixelFormatName(f)) return f;
  throw Error(std::string(what) + ": unknown pixel format '" + std::string(name) +
              "' (known: Mono8, Mono12, Mono16)");
}

int bytesPerPixel(PixelFormat format) {
  return format == PixelFormat::Mono8 ? 1 : 2;
}

}  // namespace gridscan

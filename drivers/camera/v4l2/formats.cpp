#include "drivers/camera/v4l2/formats.h"

#include <linux/videodev2.h>

#include <algorithm>
#include <bit>
#include <cstring>

#include "pipeline/core/error.h"

namespace gridscan::drivers::v4l2 {
namespace {

// V4L2's 16-bit greyscale formats are little-endian, and the images are copied as they come.
static_assert(std::endian::native == std::endian::little,
              "the V4L2 backend assumes a little-endian host");

struct Mapping {
  std::uint32_t fourcc;
  PixelFormat format;
};

// Preferred first within a PixelFormat: the device's own greyscale before a colour format's luma,
// the format of the PixelFormat's depth before a shallower one.
constexpr Mapping kTable[] = {
    {V4L2_PIX_FMT_GREY, PixelFormat::Mono8}, {V4L2_PIX_FMT_YUYV, PixelFormat::Mono8},
    {V4L2_PIX_FMT_Y12, PixelFormat::Mono12}, {V4L2_PIX_FMT_Y10, PixelFormat::Mono12},
    {V4L2_PIX_FMT_Y16, PixelFormat::Mono16},
};

}  // namespace

std::string fourccName(std::uint32_t fourcc) {
  std::string name;
  for (int i = 0; i < 4; ++i) name += char((fourcc >> (8 * i)) & 0x7f);
  name.erase(name.find_last_not_of(' ') + 1);
  if (fourcc & (1u << 31)) name += "-BE";
  return name;
}

std::optional<std::uint32_t> parseFourcc(std::string_view name) {
  if (name.empty() || name.size() > 4) return std::nullopt;
  std::uint32_t fourcc = 0;
  for (std::size_t i = 0; i < 4; ++i)
    fourcc |= std::uint32_t(std::uint8_t(i < name.size() ? name[i] : ' ')) << (8 * i);
  return fourcc;
}

std::optional<PixelFormat> deliveredAs(std::uint32_t fourcc) {
  for (const Mapping& m : kTable)
    if (m.fourcc == fourcc) return m.format;
  return std::nullopt;
}

const std::vector<std::uint32_t>& deliverableFourccs() {
  static const std::vector<std::uint32_t> all = [] {
    std::vector<std::uint32_t> out;
    for (const Mapping& m : kTable) out.push_back(m.fourcc);
    return out;
  }();
  return all;
}

std::string fourccList(const std::vector<std::uint32_t>& fourccs) {
  std::string out;
  for (const std::uint32_t f : fourccs) out += (out.empty() ? "" : ", ") + fourccName(f);
  return out.empty() ? "none" : out;
}

std::uint32_t chooseFourcc(PixelFormat format, const std::vector<std::uint32_t>& offered,
                           const std::string& device) {
  std::vector<std::uint32_t> candidates;
  for (const Mapping& m : kTable) {
    if (m.format != format) continue;
    if (std::find(offered.begin(), offered.end(), m.fourcc) != offered.end()) return m.fourcc;
    candidates.push_back(m.fourcc);
  }
  throw Error(device + ": pixel format " + std::string(pixelFormatName(format)) + " needs " +
              fourccList(candidates) + ", which the device does not offer (it offers " +
              fourccList(offered) + ")");
}

std::vector<std::string> deliverablePixelFormats(const std::vector<std::uint32_t>& offered) {
  std::vector<std::string> out;
  for (const PixelFormat p : {PixelFormat::Mono8, PixelFormat::Mono12, PixelFormat::Mono16})
    for (const std::uint32_t f : offered)
      if (deliveredAs(f) == p) {
        out.emplace_back(pixelFormatName(p));
        break;
      }
  return out;
}

std::size_t bytesPerSample(std::uint32_t fourcc) {
  return fourcc == V4L2_PIX_FMT_GREY ? 1 : 2;
}

FrameImage copyImage(std::uint32_t fourcc, const std::uint8_t* data, std::size_t size, int width,
                     int height, std::size_t bytes_per_line, const std::string& what) {
  if (!deliveredAs(fourcc))
    throw Error(what + " is in " + fourccName(fourcc) + ", which this backend does not convert");
  const std::size_t row_bytes = std::size_t(width) * bytesPerSample(fourcc);
  if (width < 1 || height < 1 || bytes_per_line < row_bytes ||
      size < bytes_per_line * std::size_t(height - 1) + row_bytes)
    throw Error(what + " holds " + std::to_string(size) + " bytes, too few for " +
                std::to_string(width) + "x" + std::to_string(height) + " " + fourccName(fourcc) +
                " with " + std::to_string(bytes_per_line) + " bytes per line");
  auto row = [&](int v) { return data + bytes_per_line * std::size_t(v); };
  switch (fourcc) {
    case V4L2_PIX_FMT_GREY: {
      Image8 image(width, height);
      for (int v = 0; v < height; ++v) std::memcpy(image.row(v), row(v), row_bytes);
      return image;
    }
    case V4L2_PIX_FMT_YUYV: {
      Image8 image(width, height);
      for (int v = 0; v < height; ++v) {
        const std::uint8_t* in = row(v);
        std::uint8_t* out = image.row(v);
        for (int u = 0; u < width; ++u) out[u] = in[2 * u];
      }
      return image;
    }
    default: {
      // Y10 and Y12 promise zeros above their bits; the mask keeps Mono12's promise if a device
      // does not.
      const int shift = fourcc == V4L2_PIX_FMT_Y10 ? 2 : 0;
      const std::uint16_t mask = fourcc == V4L2_PIX_FMT_Y10   ? 0x03ff
                                 : fourcc == V4L2_PIX_FMT_Y12 ? 0x0fff
                                                              : 0xffff;
      Image16 image(width, height);
      for (int v = 0; v < height; ++v) {
        std::memcpy(image.row(v), row(v), row_bytes);
        if (mask != 0xffff)
          for (int u = 0; u < width; ++u)
            image.row(v)[u] = std::uint16_t((image.row(v)[u] & mask) << shift);
      }
      return image;
    }
  }
}

}  // namespace gridscan::drivers::v4l2

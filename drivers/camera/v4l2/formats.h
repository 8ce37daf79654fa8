// The V4L2 pixel formats this backend delivers, and which PixelFormat each becomes. Kept apart from
// the device code so the table and the conversions are tested without a device.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/grid.h"
#include "pipeline/core/pixel_format.h"

namespace gridscan::drivers::v4l2 {

// A fourcc as v4l2-ctl prints it, trailing spaces dropped: "GREY", "Y10", "Y16-BE".
std::string fourccName(std::uint32_t fourcc);
// "GREY", "Y10" (or "Y10 "): the fourcc; std::nullopt for a name that is not 1 to 4 characters.
std::optional<std::uint32_t> parseFourcc(std::string_view name);

// GREY -> Mono8, YUYV -> Mono8 (its Y samples), Y10 -> Mono12 (shifted left by 2: a 10-bit sensor's
// full scale becomes Mono12's), Y12 -> Mono12, Y16 -> Mono16; std::nullopt for any other format.
std::optional<PixelFormat> deliveredAs(std::uint32_t fourcc);
// The formats of the table, in the order they are preferred for their PixelFormat.
const std::vector<std::uint32_t>& deliverableFourccs();

// The format to ask the device for, to deliver `format`: the first of the table's formats for it
// that `offered` holds. Throws gridscan::Error starting with `device` when there is none, listing
// what the device offers.
std::uint32_t chooseFourcc(PixelFormat format, const std::vector<std::uint32_t>& offered,
                           const std::string& device);

// The PixelFormats that some format of `offered` delivers, by name: Mono8, Mono12, Mono16 order.
std::vector<std::string> deliverablePixelFormats(const std::vector<std::uint32_t>& offered);

// "GREY, YUYV", or "none".
std::string fourccList(const std::vector<std::uint32_t>& fourccs);

// The image of one buffer of `fourcc` (one of the table's), `height` rows of `bytes_per_line`
// bytes each. Throws gridscan::Error starting with `what` when `size` is too small for it.
FrameImage copyImage(std::uint32_t fourcc, const std::uint8_t* data, std::size_t size, int width,
                     int height, std::size_t bytes_per_line, const std::string& what);

// Bytes of one pixel of `fourcc` in a row: 1 for GREY, 2 otherwise.
std::size_t bytesPerSample(std::uint32_t fourcc);

}  // namespace gridscan::drivers::v4l2

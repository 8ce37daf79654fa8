// Pixel formats by their GenICam names.
#include <gtest/gtest.h>

#include "pipeline/core/error.h"
#include "pipeline/core/pixel_format.h"

namespace gridscan {
namespace {

TEST(PixelFormat, UnknownNamesAreRefusedListingTheKnownOnes) {
  EXPECT_EQ(parsePixelFormat("Mono12", "camera"), PixelFormat::Mono12);
  try {
    parsePixelFormat("RGB8", "camera aravis:127.0.0.1");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "camera aravis:127.0.0.1: unknown pixel format 'RGB8' (known: Mono8, Mono12, "
                 "Mono16)");
  }
}

TEST(PixelFormat, NamesRoundTripAndSampleSizesFollowTheFormat) {
  for (PixelFormat f : {PixelFormat::Mono8, PixelFormat::Mono12, PixelFormat::Mono16})
    EXPECT_EQ(parsePixelFormat(pixelFormatName(f), "test"), f);
  EXPECT_EQ(bytesPerPixel(PixelFormat::Mono8), 1);
  EXPECT_EQ(bytesPerPixel(PixelFormat::Mono12), 2);
  EXPECT_EQ(bytesPerPixel(PixelFormat::Mono16), 2);
}

}  // namespace
}  // namespace gridscan

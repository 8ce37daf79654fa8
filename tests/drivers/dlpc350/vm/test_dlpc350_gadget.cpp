// The DLPC350 backend against a USB device of the VM's kernel: a configfs HID gadget 0451:6401 on
// dummy_hcd, taken from usbhid, whose firmware side fake-dlpc350 plays and records. The byte
// sequence of a run's set-up is written out here from the cited sources (docs/drivers.md, "The
// DLPC350 backend"), not from the backend's code; then a NACK, a device that stops answering, an
// unplug in the middle of a set-up, and bad input, each named, with the sequence stopped on the
// way out.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "drivers/factory.h"
#include "drivers/projector/dlpc350/dlpc350_projector.h"
#include "tests/drivers/dlpc350/vm/usb_gadget.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers::dlpc350 {
namespace {

using namespace std::chrono_literals;
namespace gadget = gridscan::testing::usb_gadget;
using gridscan::testing::errorOf;
using Lines = std::vector<std::string>;

const std::string kUri = "dlpc350:?timeout=1000";

// What start() sends: stop, pattern display mode, patterns from flash, trigger mode 1 (internal
// trigger), trigger out 1 active high with no delays (0xBB), then the read of the flash's image
// count. Flags 0x40 write with reply, 0xC0 read; the sequence byte counts from 0.
const Lines kStart = {
    "40 00 03 00 24 1a 00",        // PAT_START_STOP: stop
    "40 01 03 00 1b 1a 01",        // DISP_MODE: pattern
    "40 02 03 00 22 1a 03",        // PAT_DISP_MODE: flash
    "40 03 03 00 23 1a 01",        // PAT_TRIG_MODE: 1
    "40 04 05 00 1d 1a 00 bb bb",  // TRIG_OUT1_CTL: active high, 0 us, 0 us
    "c0 05 02 00 42 1a",           // NUM_IMAGE_IN_FLASH, read
};

// What run(10 ms, 10 ms) sends for the 12 patterns of the default sequence, from flash images
// 0..3: stop; the LUT control (12 entries, once, 12 for trigger out 2, 4 images, each minus one);
// exposure and period (10000 = 0x2710, each 4 bytes LSB first); the image-index mailbox (open 1,
// offset 0, images 0 1 2 3, close); the pattern mailbox (open 2, offset 0, 12 entries of 3
// bytes, close); validation (write, then reads until bit 7 clears: the fake answers busy once);
// start. An entry: pattern k % 3 in bits 7:2, depth 8 in 11:8, white (7) in 14:12, buffer swap
// (bit 18) on a new image's first pattern: 0x047800, 0x007804, 0x007808.
Lines runLines() {
  std::string lut;
  for (int image = 0; image < 4; ++image) lut += " 00 78 04 04 78 00 08 78 00";
  return {
      "40 06 03 00 24 1a 00",
      "40 07 06 00 31 1a 0b 00 0b 03",
      "40 08 0a 00 29 1a 10 27 00 00 10 27 00 00",
      "40 09 03 00 33 1a 01",
      "40 0a 03 00 32 1a 00",
      "40 0b 06 00 34 1a 00 01 02 03",
      "40 0c 03 00 33 1a 00",
      "40 0d 03 00 33 1a 02",
      "40 0e 03 00 32 1a 00",
      "40 0f 26 00 34 1a" + lut,
      "40 10 03 00 33 1a 00",
      "40 11 03 00 1a 1a 00",
      "c0 12 02 00 1a 1a",
      "c0 13 02 00 1a 1a",
      "40 14 03 00 24 1a 02",
  };
}

Lines concat(Lines a, const Lines& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const RunTiming kTiming{10000us, 10000us};

// A projector at `uri` with the default sequence loaded, started.
std::unique_ptr<Projector> started(const std::string& uri = kUri) {
  auto projector = makeProjector(uri);
  projector->load(PatternSequence());
  projector->start();
  return projector;
}

class Dlpc350Gadget : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { gadget::plugIn(); }
};

TEST_F(Dlpc350Gadget, ARunsSetUpIsTheBytesTheSourcesGive) {
  auto firmware = gadget::startFirmware();
  ASSERT_TRUE(gadget::usbhidBound());
  {
    auto projector = makeProjector(kUri);
    EXPECT_FALSE(gadget::usbhidBound());  // taken from the kernel's hid driver
    EXPECT_FALSE(projector->modes().host_stepped);
    EXPECT_TRUE(projector->modes().projector_run);
    projector->load(PatternSequence());
    EXPECT_EQ(gadget::received(*firmware), Lines());  // load() maps; it sends nothing
    projector->start();
    EXPECT_EQ(gadget::received(*firmware), kStart);
    projector->run(kTiming);
    EXPECT_EQ(gadget::received(*firmware), concat(kStart, runLines()));
    projector->stop();
    EXPECT_EQ(gadget::received(*firmware).back(), "40 15 03 00 24 1a 00");
  }
  EXPECT_TRUE(gadget::usbhidBound());  // given back when the projector closed
}

TEST_F(Dlpc350Gadget, PauseHoldsAndResumeGoesOn) {
  auto firmware = gadget::startFirmware();
  auto projector = std::make_unique<Dlpc350Projector>("?timeout=1000");
  EXPECT_EQ(projector->location(), gadget::kLocation);
  projector->load(PatternSequence());
  projector->start();
  projector->run(kTiming);
  projector->pause();
  projector->resume();
  projector.reset();  // stops the sequence on the way out
  const Lines lines = gadget::received(*firmware);
  ASSERT_EQ(lines.size(), kStart.size() + runLines().size() + 3);
  EXPECT_EQ(lines[lines.size() - 3], "40 15 03 00 24 1a 01");
  EXPECT_EQ(lines[lines.size() - 2], "40 16 03 00 24 1a 02");
  EXPECT_EQ(lines[lines.size() - 1], "40 17 03 00 24 1a 00");
}

TEST_F(Dlpc350Gadget, ANackNamesTheCommandAndTheSequenceIsStopped) {
  auto firmware = gadget::startFirmware({"--nack", "1a29"});
  auto projector = started();
  EXPECT_EQ(errorOf([&] { projector->run(kTiming); }),
            kUri +
                ": the DLPC350 refused PAT_EXPO_PRD (0x1A29) (NACK: an unknown command or a "
                "bad parameter)");
  const Lines lines = gadget::received(*firmware);
  ASSERT_EQ(lines.size(), kStart.size() + 4);
  EXPECT_EQ(lines[kStart.size() + 2], runLines()[2]);  // the exposure, as sent
  EXPECT_EQ(lines.back(), "40 09 03 00 24 1a 00");     // then stop
}

TEST_F(Dlpc350Gadget, ADeviceThatStopsAnsweringTimesOutNamingTheCommand) {
  auto firmware = gadget::startFirmware({"--silent-from", "8"});
  const std::string uri = "dlpc350:?timeout=300";
  auto projector = started(uri);
  EXPECT_EQ(errorOf([&] { projector->run(kTiming); }),
            uri + ": PAT_EXPO_PRD (0x1A29): the device did not answer within 300 ms");
  EXPECT_EQ(gadget::received(*firmware).back(), "40 09 03 00 24 1a 00");  // the stop it tried
  EXPECT_EQ(errorOf([&] { projector->stop(); }),
            uri + ": PAT_START_STOP (0x1A24): the device did not answer within 300 ms");
  EXPECT_FALSE(projector->started());
}

TEST_F(Dlpc350Gadget, AnUnplugInTheMiddleOfASetUpIsNamedAndAMissingDeviceToo) {
  auto firmware = gadget::startFirmware({"--unplug-at", "11", "--udc", gadget::kUdcFile});
  auto projector = started();
  const std::string error = errorOf([&] { projector->run(kTiming); });
  EXPECT_TRUE(error.starts_with(kUri + ": MBOX_DATA (0x1A34): the device is gone (unplugged?)"))
      << error;
  EXPECT_EQ(firmware->wait(10s), 0);
  EXPECT_EQ(gadget::received(*firmware).back(), runLines()[5]);  // the image LUT, last seen
  gadget::waitUnplugged();
  const std::string stop_error = errorOf([&] { projector->stop(); });
  EXPECT_TRUE(stop_error.starts_with(kUri + ": PAT_START_STOP (0x1A24): the device is gone"))
      << stop_error;
  projector.reset();
  EXPECT_EQ(errorOf([] { makeProjector("dlpc350:"); }),
            "dlpc350:: no DLPC350 (USB 0451:6401) is attached");
  gadget::plugIn();
}

TEST_F(Dlpc350Gadget, AnotherLocationIsNamedWithWhereTheDeviceIs) {
  EXPECT_EQ(errorOf([] { makeProjector("dlpc350:1-5"); }),
            "dlpc350:1-5: no DLPC350 (USB 0451:6401) is attached at 1-5 (there is one at 1-1)");
  auto firmware = gadget::startFirmware();
  auto projector = std::make_unique<Dlpc350Projector>(gadget::kLocation);
  EXPECT_EQ(projector->location(), gadget::kLocation);
}

TEST_F(Dlpc350Gadget, BadTimingIsRefusedBeforeAnythingIsSent) {
  auto firmware = gadget::startFirmware();
  auto projector = started();
  EXPECT_EQ(errorOf([&] {
              projector->run({9900us, 10000us});
            }),
            kUri +
                ": run timing: exposure 9900 us is shorter than the period 10000 us by 100 us; "
                "the DLPC350 takes an exposure equal to the period or shorter by at least "
                "230 us");
  EXPECT_EQ(errorOf([&] { projector->show(0); }),
            kUri + ": the projector cannot be stepped by the host; it runs sequences (run())");
  EXPECT_EQ(gadget::received(*firmware), kStart);
  projector->run({9770us, 10000us});  // shorter by exactly the minimum
}

TEST_F(Dlpc350Gadget, ASequenceLongerThanTheDeviceHoldsIsRefusedAtLoad) {
  auto firmware = gadget::startFirmware();
  auto projector = makeProjector(kUri);
  PatternSpec spec;
  spec.steps = 64;
  EXPECT_EQ(errorOf([&] { projector->load(PatternSequence(spec)); }),
            kUri + ": the sequence has 192 patterns; the DLPC350's pattern LUT holds 128");
  EXPECT_EQ(gadget::received(*firmware), Lines());
}

TEST_F(Dlpc350Gadget, TooFewFlashImagesAreNamedAtStart) {
  auto firmware = gadget::startFirmware({"--images", "3"});
  auto projector = makeProjector(kUri + "&image=1");
  projector->load(PatternSequence());
  EXPECT_EQ(errorOf([&] { projector->start(); }),
            kUri +
                "&image=1: the sequence needs flash images 1..4, and the DLPC350's flash holds "
                "3 images");
  EXPECT_FALSE(projector->started());
  EXPECT_EQ(gadget::received(*firmware).back(), "40 06 03 00 24 1a 00");
}

TEST_F(Dlpc350Gadget, ASequenceTheDeviceFindsInvalidIsNamedAndStopped) {
  auto firmware = gadget::startFirmware({"--validate-status", "03"});
  auto projector = started();
  EXPECT_EQ(errorOf([&] { projector->run(kTiming); }),
            kUri +
                ": the DLPC350 found the pattern sequence invalid (LUT_VALID (0x1A1A) status "
                "0x03): the exposure or frame period settings are invalid; the pattern "
                "numbers in the LUT are invalid");
  EXPECT_EQ(gadget::received(*firmware).back(), "40 14 03 00 24 1a 00");
}

}  // namespace
}  // namespace gridscan::drivers::dlpc350

// A DLP LightCrafter 4500 (DLPC350 controller) as a Projector, over USB HID (URI: dlpc350_uri.h).
// Projector-run only: run() sets up and starts the loaded sequence from the flash images
// (dlpc350_lut.h), internally triggered at the run's exposure and period, with trigger out 1
// framing each pattern's exposure, for the camera's hardware trigger. The host cannot step it:
// the DLPC350 advances on TRIG_IN_1, a wire the host does not drive over USB. Every command asks
// for the device's answer; a NACK, a timeout or a device gone is an error naming the command, and
// the sequence is stopped on the way out. docs/drivers.md, "The DLPC350 backend".
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/projector.h"
#include "drivers/projector/dlpc350/dlpc350_lut.h"
#include "drivers/projector/dlpc350/dlpc350_uri.h"
#include "drivers/projector/dlpc350/dlpc350_usb.h"

namespace gridscan::drivers::dlpc350 {

class Dlpc350Projector final : public Projector {
 public:
  // `argument` is the URI's, after "dlpc350:". Throws gridscan::Error naming the URI for a bad
  // argument or a device that is not there or cannot be had.
  explicit Dlpc350Projector(std::string_view argument);
  // Stops the sequence if it was started; a failure to is dropped (the device may be gone).
  ~Dlpc350Projector() override;

  // Started, after run(): holds the pattern on the screen; resume() goes on from it.
  void pause();
  void resume();

  const std::string& location() const { return usb_.location(); }

 private:
  void doLoad(const PatternSequence& sequence) override;
  void doStart() override;
  void doStop() override;
  void doRun(const RunTiming& timing) override;

  // Send one command and read the device's answer, a read's data. Throw naming the command for a
  // NACK, an answer to another command, a read with no data, or a USB failure.
  void write(const Command& command, std::span<const std::uint8_t> payload);
  std::vector<std::uint8_t> read(const Command& command);
  Reply exchange(bool read, const Command& command, std::span<const std::uint8_t> payload);
  void setUpRun(const RunTiming& timing);
  void writeMailbox(Mailbox mailbox, const std::vector<std::uint8_t>& data);
  void validate();
  // The sequence stopped, or as near as the device allows: errors are dropped.
  void stopQuietly();

  Dlpc350Uri uri_;
  UsbHid usb_;
  std::uint8_t sequence_ = 0;  // the next message's sequence byte
  FlashSequence flash_;
};

}  // namespace gridscan::drivers::dlpc350

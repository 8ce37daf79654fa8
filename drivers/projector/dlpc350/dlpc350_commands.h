// The DLPC350 commands the backend sends, and their payloads, with no USB in it: display and
// pattern modes, the pattern sequence's start, pause and stop, its exposure and period, its LUT
// configuration and mailbox, the validation status, and trigger out 1. Codes, byte layouts and
// limits as docs/drivers.md, "The DLPC350 backend", cites them.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/projector/dlpc350/dlpc350_framing.h"

namespace gridscan::drivers::dlpc350 {

inline constexpr Command kDisplayMode{0x1A, 0x1B, "DISP_MODE"};
inline constexpr Command kPatternSource{0x1A, 0x22, "PAT_DISP_MODE"};
inline constexpr Command kPatternTriggerMode{0x1A, 0x23, "PAT_TRIG_MODE"};
inline constexpr Command kPatternStartStop{0x1A, 0x24, "PAT_START_STOP"};
inline constexpr Command kExposurePeriod{0x1A, 0x29, "PAT_EXPO_PRD"};
inline constexpr Command kPatternConfig{0x1A, 0x31, "PAT_CONFIG"};
inline constexpr Command kMailboxAddress{0x1A, 0x32, "MBOX_ADDRESS"};
inline constexpr Command kMailboxControl{0x1A, 0x33, "MBOX_CONTROL"};
inline constexpr Command kMailboxData{0x1A, 0x34, "MBOX_DATA"};
inline constexpr Command kLutValidate{0x1A, 0x1A, "LUT_VALID"};
inline constexpr Command kTriggerOut1{0x1A, 0x1D, "TRIG_OUT1_CTL"};
inline constexpr Command kImagesInFlash{0x1A, 0x42, "NUM_IMAGE_IN_FLASH"};

// The device's limits: LUT entries, image-index entries, patterns counted for trigger out 2.
constexpr int kMaxLutEntries = 128;
constexpr int kMaxImageEntries = 64;
constexpr int kMaxTriggerOut2Patterns = 256;
// Between exposure and period: either equal, or the exposure shorter by at least this.
constexpr std::chrono::microseconds kMinDarkTime{230};

enum class DisplayMode : std::uint8_t { kVideo = 0, kPattern = 1 };
enum class PatternSource : std::uint8_t { kVideoPort = 0, kFlash = 3 };
// Mode 0: VSYNC starts the sequence; mode 1: an internal or external (TRIG_IN) trigger does.
enum class TriggerMode : std::uint8_t { kVsync = 0, kInternalOrExternal = 1 };
enum class SequenceAction : std::uint8_t { kStop = 0, kPause = 1, kStart = 2 };
enum class Mailbox : std::uint8_t { kClosed = 0, kImageIndex = 1, kPatternLut = 2 };
// A LUT entry's trigger: the internal clock, TRIG_IN_1's rising or falling edge, or none (the
// pattern follows the previous one).
enum class EntryTrigger : std::uint8_t {
  kInternal = 0,
  kExternalRising = 1,
  kExternalFalling = 2,
  kNone = 3
};
// The LEDs lit for a pattern: bit 0 red, bit 1 green, bit 2 blue.
enum class Leds : std::uint8_t {
  kNone = 0,
  kRed = 1,
  kGreen = 2,
  kYellow = 3,
  kBlue = 4,
  kMagenta = 5,
  kCyan = 6,
  kWhite = 7
};

inline std::vector<std::uint8_t> oneByte(auto value) {
  return {static_cast<std::uint8_t>(value)};
}

// One pattern of the LUT, 24 bits: trigger (1:0), pattern number (7:2), bit depth (11:8), LEDs
// (14:12), invert (16), insert black (17), buffer swap (18), trigger out 1 held from the previous
// pattern (19); sent least significant byte first.
struct LutEntry {
  EntryTrigger trigger = EntryTrigger::kInternal;
  int pattern = 0;    // the bit-plane group of the image: 0..24
  int bit_depth = 8;  // 1..8
  Leds leds = Leds::kWhite;
  bool invert = false;
  bool insert_black = false;
  bool buffer_swap = false;
  bool trigger_out_previous = false;
};
// Throws gridscan::Error when a field is out of its range.
std::uint32_t lutWord(const LutEntry& entry);
std::vector<std::uint8_t> patternLutData(const std::vector<LutEntry>& entries);
// The image-index mailbox's data: one byte an image. TI's dlpc350_api sends a two-entry list in
// reverse order, so this does too.
std::vector<std::uint8_t> imageLutData(const std::vector<std::uint8_t>& images);

// PAT_CONFIG: entries, repeat, patterns for trigger out 2 and images, each count sent minus one.
// Throws gridscan::Error when a count is outside its range.
std::vector<std::uint8_t> patternConfigPayload(int lut_entries, bool repeat,
                                               int trigger_out2_patterns, int images);

// Why the device would refuse `exposure` and `period`, or nothing when it takes them.
std::optional<std::string> timingProblem(std::chrono::microseconds exposure,
                                         std::chrono::microseconds period);
// PAT_EXPO_PRD: exposure then period, microseconds, 4 bytes each. Throws what timingProblem says.
std::vector<std::uint8_t> exposurePeriodPayload(std::chrono::microseconds exposure,
                                                std::chrono::microseconds period);

// TRIG_OUT1_CTL: polarity (1 = active low), then the rising and the falling edge's delay, in steps
// of 107.2 ns from -20.05 us; kNoDelay is 0.
constexpr std::uint8_t kNoDelay = 0xBB;
std::vector<std::uint8_t> triggerOut1Payload(bool active_low, std::uint8_t rising,
                                             std::uint8_t falling);

// The LUT_VALID read's status byte: bit 7 set while validation runs; bits 0..4 what is wrong.
constexpr std::uint8_t kValidationBusy = 0x80;
// The meanings of the set bits 0..4, "; "-joined; empty when none is set.
std::string validationProblems(std::uint8_t status);

}  // namespace gridscan::drivers::dlpc350

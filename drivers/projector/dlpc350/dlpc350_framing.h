// The DLPC350's USB HID framing, with no USB in it: a command is one message of a 4-byte header
// (flags, sequence, length) and a text (the two command bytes, then the payload), sent as 64-byte
// reports; the device answers with one report of the same header shape. docs/drivers.md, "The
// DLPC350 backend", cites where each byte comes from.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace gridscan::drivers::dlpc350 {

constexpr std::size_t kReportSize = 64;
using Report = std::array<std::uint8_t, kReportSize>;

// The flags byte: bit 7 read (1) or write (0), bit 6 the host wants a reply, bit 5 the device's
// error (NACK), bits 2:0 the destination (0, the projector control endpoint).
constexpr std::uint8_t kFlagRead = 0x80;
constexpr std::uint8_t kFlagReply = 0x40;
constexpr std::uint8_t kFlagNack = 0x20;

constexpr std::size_t kHeaderSize = 4;
// The longest text (command bytes and payload) one message carries.
constexpr std::size_t kMaxText = 512;

// A USB command: CMD2 is the high byte of its code (0x1A24: CMD2 0x1A, CMD3 0x24); `name` is the
// one TI's dlpc350_api gives it, for messages.
struct Command {
  std::uint8_t cmd2 = 0;
  std::uint8_t cmd3 = 0;
  const char* name = "";
};

// "PAT_START_STOP (0x1A24)".
std::string commandText(const Command& command);

// The reports of one message, every one asking for a reply. The first holds the header and the
// text's first 60 bytes; each further report carries the next 64 bytes of the text, zero-padded,
// with no header. The length field counts the text: 2 + payload. Throws gridscan::Error when the
// text is longer than kMaxText.
std::vector<Report> frameMessage(bool read, std::uint8_t sequence, const Command& command,
                                 std::span<const std::uint8_t> payload);

// A reply as the device sent it: its header, and the data after it (at most one report's worth,
// 60 bytes; `length` says how many the device claimed).
struct Reply {
  std::uint8_t flags = 0;
  std::uint8_t sequence = 0;
  std::size_t length = 0;
  std::vector<std::uint8_t> data;
  bool nack() const { return (flags & kFlagNack) != 0; }
};

Reply parseReply(const Report& report);

// "1a 24 02": bytes as lowercase hex, for messages and logs.
std::string hexText(std::span<const std::uint8_t> bytes);

}  // namespace gridscan::drivers::dlpc350

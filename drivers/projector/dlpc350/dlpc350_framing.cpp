#include "drivers/projector/dlpc350/dlpc350_framing.h"

#include <algorithm>
#include <cstdio>

#include "pipeline/core/error.h"

namespace gridscan::drivers::dlpc350 {

std::string commandText(const Command& command) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%02X%02X", command.cmd2, command.cmd3);
  return std::string(command.name) + " (" + code + ")";
}

std::vector<Report> frameMessage(bool read, std::uint8_t sequence, const Command& command,
                                 std::span<const std::uint8_t> payload) {
  // The code goes least significant byte first, like every multi-byte field.
  std::vector<std::uint8_t> text{command.cmd3, command.cmd2};
  text.insert(text.end(), payload.begin(), payload.end());
  if (text.size() > kMaxText)
    throw Error(commandText(command) + ": a message of " + std::to_string(text.size()) +
                " bytes is longer than the " + std::to_string(kMaxText) +
                " bytes the DLPC350 takes");
  std::vector<Report> reports(1);
  Report& first = reports[0];
  first.fill(0);
  first[0] = static_cast<std::uint8_t>((read ? kFlagRead : 0) | kFlagReply);
  first[1] = sequence;
  first[2] = static_cast<std::uint8_t>(text.size() & 0xFF);
  first[3] = static_cast<std::uint8_t>(text.size() >> 8);
  std::size_t sent = std::min(text.size(), kReportSize - kHeaderSize);
  std::copy_n(text.begin(), sent, first.begin() + kHeaderSize);
  while (sent < text.size()) {
    Report& next = reports.emplace_back();
    next.fill(0);
    const std::size_t n = std::min(text.size() - sent, kReportSize);
    std::copy_n(text.begin() + static_cast<std::ptrdiff_t>(sent), n, next.begin());
    sent += n;
  }
  return reports;
}

Reply parseReply(const Report& report) {
  Reply reply;
  reply.flags = report[0];
  reply.sequence = report[1];
  reply.length = std::size_t{report[2]} | std::size_t{report[3]} << 8;
  const std::size_t n = std::min(reply.length, kReportSize - kHeaderSize);
  reply.data.assign(report.begin() + kHeaderSize,
                    report.begin() + static_cast<std::ptrdiff_t>(kHeaderSize + n));
  return reply;
}

std::string hexText(std::span<const std::uint8_t> bytes) {
  std::string out;
  for (const std::uint8_t b : bytes) {
    char hex[4];
    std::snprintf(hex, sizeof hex, "%02x", b);
    if (!out.empty()) out += ' ';
    out += hex;
  }
  return out;
}

}  // namespace gridscan::drivers::dlpc350

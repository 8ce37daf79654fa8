// The DLPC350's HID framing against TI's own examples: the read, write and read-response examples
// of the DLPC900 programmer's guide (DLPU018, tables 1-5, 1-6 and 1-7; the DLPC900 shares the
// DLPC350's framing), and a message longer than one report as TI's dlpc350_api splits it.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "drivers/projector/dlpc350/dlpc350_commands.h"
#include "drivers/projector/dlpc350/dlpc350_framing.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers::dlpc350 {
namespace {

using gridscan::testing::errorOf;

// The report's first bytes; the rest must be zero.
void expectReport(const Report& report, const std::vector<std::uint8_t>& head) {
  ASSERT_LE(head.size(), report.size());
  for (std::size_t i = 0; i < report.size(); ++i)
    EXPECT_EQ(report[i], i < head.size() ? head[i] : 0) << "byte " << i;
}

TEST(Dlpc350Framing, TheReadExampleOfTisGuide) {
  // Table 1-5: flags 0xC0 (read, reply), sequence 0x11, length 2, command 0x1100 LSB first.
  const auto reports = frameMessage(true, 0x11, Command{0x11, 0x00, "CURTAIN"}, {});
  ASSERT_EQ(reports.size(), 1u);
  expectReport(reports[0], {0xC0, 0x11, 0x02, 0x00, 0x00, 0x11});
}

TEST(Dlpc350Framing, TheWriteExampleOfTisGuideAsksForAReply) {
  // Table 1-7, curtain colour 511, 511, 511: flags 0x00 there; this backend always sets bit 6
  // (reply) so that a NACK is seen, which makes it 0x40.
  const std::vector<std::uint8_t> payload{0xFF, 0x01, 0xFF, 0x01, 0xFF, 0x01};
  const auto reports = frameMessage(false, 0x12, Command{0x11, 0x00, "CURTAIN"}, payload);
  ASSERT_EQ(reports.size(), 1u);
  expectReport(reports[0],
               {0x40, 0x12, 0x08, 0x00, 0x00, 0x11, 0xFF, 0x01, 0xFF, 0x01, 0xFF, 0x01});
}

TEST(Dlpc350Framing, TheReadResponseExampleOfTisGuide) {
  // Table 1-6: flags 0xC0, sequence 0x11, length 6, then the data.
  Report report{};
  const std::uint8_t bytes[] = {0xC0, 0x11, 0x06, 0x00, 0xFF, 0x01, 0xFF, 0x01, 0xFF, 0x01};
  std::copy(std::begin(bytes), std::end(bytes), report.begin());
  const Reply reply = parseReply(report);
  EXPECT_EQ(reply.flags, 0xC0);
  EXPECT_EQ(reply.sequence, 0x11);
  EXPECT_EQ(reply.length, 6u);
  EXPECT_EQ(reply.data, (std::vector<std::uint8_t>{0xFF, 0x01, 0xFF, 0x01, 0xFF, 0x01}));
  EXPECT_FALSE(reply.nack());
}

TEST(Dlpc350Framing, TheErrorBitIsANack) {
  Report report{};
  report[0] = 0x40 | kFlagNack;
  report[1] = 7;
  const Reply reply = parseReply(report);
  EXPECT_TRUE(reply.nack());
  EXPECT_EQ(reply.sequence, 7);
  EXPECT_TRUE(reply.data.empty());
}

TEST(Dlpc350Framing, AReplyClaimingMoreThanAReportKeepsOneReportsData) {
  Report report{};
  report[2] = 0x00;
  report[3] = 0x01;  // 256 bytes claimed
  const Reply reply = parseReply(report);
  EXPECT_EQ(reply.length, 256u);
  EXPECT_EQ(reply.data.size(), 60u);
}

TEST(Dlpc350Framing, ALongMessageGoesOnInHeaderlessReports) {
  // A full pattern LUT: 128 entries of 3 bytes, 386 bytes of text with the command bytes. The
  // first report carries 60 of them after the header, then 64 a report (TI's DLPC350_SendMsg).
  std::vector<std::uint8_t> payload(384);
  for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<std::uint8_t>(i);
  const auto reports = frameMessage(false, 3, kMailboxData, payload);
  ASSERT_EQ(reports.size(), 7u);  // 60 + 6 * 64 >= 386 > 60 + 5 * 64
  EXPECT_EQ(reports[0][0], 0x40);
  EXPECT_EQ(reports[0][1], 3);
  EXPECT_EQ(reports[0][2], 386 & 0xFF);
  EXPECT_EQ(reports[0][3], 386 >> 8);
  EXPECT_EQ(reports[0][4], 0x34);
  EXPECT_EQ(reports[0][5], 0x1A);
  EXPECT_EQ(reports[0][6], 0);
  EXPECT_EQ(reports[0][63], 57);  // payload byte 57: text byte 59
  EXPECT_EQ(reports[1][0], 58);   // text byte 60
  EXPECT_EQ(reports[5][63], (58 + 5 * 64 - 1) & 0xFF);
  EXPECT_EQ(reports[6][0], (58 + 5 * 64) & 0xFF);
  EXPECT_EQ(reports[6][1], (58 + 5 * 64 + 1) & 0xFF);
  // 386 - 60 - 5 * 64 = 6 bytes, then padding.
  EXPECT_EQ(reports[6][5], (58 + 5 * 64 + 5) & 0xFF);
  EXPECT_EQ(reports[6][6], 0);
}

TEST(Dlpc350Framing, AMessageLongerThanTheDeviceTakesIsRefused) {
  const std::vector<std::uint8_t> payload(511);
  EXPECT_EQ(errorOf([&] { frameMessage(false, 0, kMailboxData, payload); }),
            "MBOX_DATA (0x1A34): a message of 513 bytes is longer than the 512 bytes the DLPC350 "
            "takes");
}

TEST(Dlpc350Framing, CommandsAreNamedWithTheirCodes) {
  EXPECT_EQ(commandText(kPatternStartStop), "PAT_START_STOP (0x1A24)");
  EXPECT_EQ(hexText(std::vector<std::uint8_t>{0x1A, 0x24, 0x02}), "1a 24 02");
}

}  // namespace
}  // namespace gridscan::drivers::dlpc350

// A scan's own pattern sequence (docs/protocol.md, scan's `sequence`): `gridscan scan --sequence`
// scans with it, for that scan only; its patches (entries, metadata, frame sets) and `status` name
// it and decode to the simulator's truth; bad text, a sequence for another projector size and a
// field of the wrong type are bad_argument errors naming the field, and start nothing.
#include <gtest/gtest.h>

#include "daemon/server/protocol.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

using nlohmann::json;

// The tolerance of gridscand's default-pattern tests (test_gridscand_scan.cpp): RMS under 0.1 mm
// against the truth, more than 95% of the truth's pixels decoded, none off the truth.
void expectTruth(const DepthPatch& patch, int views, const std::string& what) {
  const TruthComparison c = compareWithTruth(patch, views);
  std::printf("%s: %zu of %zu truth pixels decoded, %zu off the truth, RMS %.4f mm\n", what.c_str(),
              c.both, c.truth_valid, c.decoded_only, c.rms_mm);
  EXPECT_LT(c.rms_mm, 0.1) << what;
  EXPECT_GT(double(c.both), 0.95 * double(c.truth_valid)) << what;
  EXPECT_EQ(c.decoded_only, 0u) << what;
}

class GridscandSequence : public ::testing::TestWithParam<std::string> {};

TEST_P(GridscandSequence, AScanWithItsOwnSequenceDecodesToTheTruthAndItsPatchesNameIt) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  const std::string configured = client.devices()["pattern"];
  const PatternSequence sequence = PatternSequence::parse(GetParam());
  ASSERT_NE(sequence.text(), configured) << "the test needs a sequence other than the config's";

  const RunResult scan = runGridscan({"scan", "--views", "2", "--record", "--sequence", GetParam(),
                                      "--endpoint", daemon.control()},
                                     dir / "scan");
  ASSERT_EQ(scan.status, 0) << scan.out << scan.err;
  EXPECT_CONTAINS(scan.out, "scan 1 done: patches 1 2");
  for (const json& entry : client.list(1)) {
    EXPECT_EQ(entry["pattern"], sequence.text()) << entry.dump();
    const DepthPatch patch = client.get(entry["id"]);
    EXPECT_EQ(patch.metadata().pattern, sequence.text());
    const FrameSet frames = client.getFrames(entry["id"]);
    EXPECT_EQ(frames.sequence, sequence);
    EXPECT_EQ(int(frames.frames.size()), sequence.count());
    expectTruth(patch, 2, GetParam() + " view " + std::to_string(patch.metadata().view));
  }
  // status says what the scan ran.
  const json last = client.status()["last_scan"];
  EXPECT_EQ(last["id"], 1) << last.dump();
  EXPECT_EQ(last["record"], true) << last.dump();
  EXPECT_EQ(last["sequence"], sequence.text()) << last.dump();
  const RunResult status = runGridscan({"status", "--endpoint", daemon.control()}, dir / "status");
  ASSERT_EQ(status.status, 0) << status.err;
  EXPECT_CONTAINS(status.out, "last scan    1: 2 of 2 views stored, sequence " + sequence.text() +
                                  ", recording frames");

  // For that scan only: the next runs the config's pattern again.
  const std::uint64_t next = scanAndWait(client, 1);
  ASSERT_NE(next, 0u);
  EXPECT_EQ(client.list(next).at(0)["pattern"], configured);
  EXPECT_EQ(client.status()["last_scan"]["sequence"], configured);
  EXPECT_EQ(client.status()["last_scan"]["record"], false);
  EXPECT_EQ(client.devices()["pattern"], configured);
}

// Another codec and step count, and the Gray code with its own period; gamma as the simulated
// projector's, as the config's pattern has it.
INSTANTIATE_TEST_SUITE_P(Codecs, GridscandSequence,
                         ::testing::Values("nt:steps=5;gamma=2.2", "gray:steps=4;gamma=2.2"));

std::string errorOf(client::Client& client, json request) {
  try {
    client.request(std::move(request));
  } catch (const client::ProtocolError& e) {
    return e.code() + ": " + e.what();
  }
  return "no error";
}

TEST(GridscandSequenceErrors, BadSequencesAreBadArgumentsNamingTheFieldAndStartNothing) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  const json devices = client.devices();
  const int width = devices["projector"]["width"], height = devices["projector"]["height"];
  const std::string size = std::to_string(width) + "x" + std::to_string(height);

  std::string error = errorOf(client, {{"command", "scan"}, {"sequence", 5}});
  EXPECT_CONTAINS(error, "bad_argument: scan: 'sequence' must be a pattern sequence's text");
  error = errorOf(client, {{"command", "scan"}, {"sequence", "het:steps=99"}});
  EXPECT_CONTAINS(error, "bad_argument: scan: 'sequence': ");
  EXPECT_CONTAINS(error, "steps");
  error = errorOf(client, {{"command", "scan"}, {"sequence", "fringes"}});
  EXPECT_CONTAINS(error, "bad_argument: scan: 'sequence': ");
  error = errorOf(client, {{"command", "scan"}, {"sequence", "het:size=800x600"}});
  EXPECT_CONTAINS(error, "bad_argument: scan: 'sequence' \"het:");
  EXPECT_CONTAINS(error, "the pattern is for a 800x600 projector, the rig's is " + size +
                             " (set size=" + size + ")");

  const json status = client.status();
  EXPECT_EQ(status["state"], "idle");
  EXPECT_EQ(status["scans"], 0) << "no scan was started";
  EXPECT_EQ(client.list().size(), 0u);

  // The same through the CLI: the daemon's message, exit 1.
  const RunResult cli = runGridscan(
      {"scan", "--sequence", "het:size=800x600", "--endpoint", daemon.control()}, dir / "cli");
  EXPECT_EQ(cli.status, 1);
  EXPECT_CONTAINS(cli.err, "(set size=" + size + ") [bad_argument]");

  // A sequence is no way past a running scan.
  const std::uint64_t running = client.scan(kSceneViews);
  error = errorOf(client, {{"command", "scan"}, {"sequence", "nt:steps=5;gamma=2.2"}});
  EXPECT_CONTAINS(error, "busy: scan: scan " + std::to_string(running) + " is running");
  client.cancel();
  EXPECT_TRUE(waitUntilIdle(client));
}

}  // namespace
}  // namespace gridscan::testing

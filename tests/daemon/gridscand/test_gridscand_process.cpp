// `gridscan process --from ENDPOINT --scan ID|new` against a live gridscand: a 4-view scan (the
// part scene's turntable has 8 positions) processed as it is stored gives the folder form's mesh,
// byte for byte, from the same scan's pulled .gsp files; a client started after the first view was
// stored, or after the scan ended, still gets every view; a cancelled scan, an unknown scan and a
// missing daemon are clear errors that write no mesh.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/io/ply_read.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/child_process.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"
#include "tests/support/test_environment.h"

namespace gridscan::testing {
namespace {

namespace fs = std::filesystem;

// Asks the status every 20 ms until scan `id` has stored `views` views or has ended; false if
// neither came within kPatience.
bool waitForStored(client::Client& daemon, std::uint64_t id, int views) {
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (std::chrono::steady_clock::now() < deadline) {
    const nlohmann::json status = daemon.status();
    const nlohmann::json& scan = status["scan"];
    if (!scan.is_object() || scan["id"] != id || scan["stored"].get<int>() >= views) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The lines of `text` that start with `start`.
std::vector<std::string> linesStartingWith(const std::string& text, const std::string& start) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.starts_with(start)) lines.push_back(line);
  return lines;
}

// The received line's counts: listed at the start, from the stream, fetched by id; all -1 when
// the line is not there.
std::array<int, 3> receivedCounts(const std::string& out, int views) {
  // Parsed by hand: std::regex trips GCC 12's -Wmaybe-uninitialized under the sanitizers.
  for (const std::string& line :
       linesStartingWith(out, "  received     " + std::to_string(views) + " views (")) {
    const std::size_t colon = line.find(" s: ");
    std::array<int, 3> counts{};
    if (colon != std::string::npos &&
        std::sscanf(line.c_str() + colon,
                    " s: %d listed at the start, %d from the stream, %d fetched by id", &counts[0],
                    &counts[1], &counts[2]) == 3)
      return counts;
  }
  return {-1, -1, -1};
}

TEST(GridscanProcessLive, AScanProcessedAsItIsStoredGivesTheFolderFormsMesh) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  const fs::path live_ply = dir / "live.ply", folder_ply = dir / "folder.ply";
  const RunResult live = runGridscan({"process", "--from", daemon.control(), "--scan", "new",
                                      "--views", "4", "-o", live_ply.string(), "--threads", "2"},
                                     dir / "live");
  ASSERT_EQ(live.status, 0) << live.out << live.err;
  const RunResult pull = runGridscan(
      {"pull", "--scan", "1", "--out", (dir / "pulled").string(), "--endpoint", daemon.control()},
      dir / "pull");
  ASSERT_EQ(pull.status, 0) << pull.err;
  const RunResult folder = runGridscan(
      {"process", (dir / "pulled").string(), "-o", folder_ply.string(), "--threads", "2"},
      dir / "folder");
  ASSERT_EQ(folder.status, 0) << folder.out << folder.err;

  EXPECT_CONTAINS(live.out, "gridscan process: scan 1 from " + daemon.control() +
                                ", 4 views, each aligned as it is stored");
  const std::array<int, 3> counts = receivedCounts(live.out, 4);
  EXPECT_EQ(counts[0] + counts[1] + counts[2], 4) << live.out;
  // The same patches, aligned by the same chain, merge into the same file.
  const std::vector<std::string> pairs = linesStartingWith(live.out, "  align        view");
  EXPECT_EQ(pairs.size(), 3u) << live.out;
  EXPECT_EQ(pairs, linesStartingWith(folder.out, "  align        view"));
  const std::string live_bytes = slurp(live_ply), folder_bytes = slurp(folder_ply);
  EXPECT_EQ(live_bytes.size(), folder_bytes.size());
  EXPECT_TRUE(live_bytes == folder_bytes) << "the two PLY files differ";
  EXPECT_GT(readPly(live_ply).faces.size(), 0u);
}

// Started after the scan's first view was stored, the client lists and fetches what is there and
// takes the rest as it comes; started after the scan ended, it lists and fetches every view. Both
// merge the same patches (unaligned here: the alignment is the first test's) into the same file.
TEST(GridscanProcessLive, AClientStartedLateStillGetsEveryView) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  const std::uint64_t id = client.scan(4);
  ASSERT_TRUE(waitForStored(client, id, 1));
  const auto args = [&](const std::string& name) {
    return std::vector<std::string>{"process",
                                    "--from",
                                    daemon.control(),
                                    "--scan",
                                    std::to_string(id),
                                    "--no-align",
                                    "-o",
                                    (dir / (name + ".ply")).string()};
  };
  // The daemon held while the client starts, so that the client's first requests meet the scan
  // still running (a view of this rig takes a fraction of a second); what the test asserts holds
  // either way.
  ASSERT_EQ(::kill(daemon.process().pid(), SIGSTOP), 0);
  ChildProcess late(cliExecutable(), args("late"), (dir / "late.log").string());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(::kill(daemon.process().pid(), SIGCONT), 0);
  ASSERT_EQ(late.wait(kPatience).value_or(-1), 0) << late.output();
  ASSERT_TRUE(waitUntilIdle(client));
  const RunResult after = runGridscan(args("after"), dir / "after");
  ASSERT_EQ(after.status, 0) << after.out << after.err;

  const std::array<int, 3> counts = receivedCounts(late.output(), 4);
  EXPECT_GE(counts[0], 1) << late.output();
  EXPECT_EQ(counts[0] + counts[1] + counts[2], 4) << late.output();
  EXPECT_CONTAINS(after.out, "gridscan process: scan 1 from " + daemon.control() +
                                 ", 4 views (the scan had ended)");
  EXPECT_EQ(receivedCounts(after.out, 4), (std::array<int, 3>{4, 0, 0})) << after.out;
  EXPECT_TRUE(slurp(dir / "late.ply") == slurp(dir / "after.ply")) << "the two PLY files differ";
}

TEST(GridscanProcessLive, ACancelledOrUnknownScanOrNoDaemonIsAClearErrorAndNoMesh) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  const fs::path ply = dir / "merged.ply";
  // A scan the command starts itself, cancelled once it has stored a view.
  ChildProcess live(
      cliExecutable(),
      {"process", "--from", daemon.control(), "--scan", "new", "--views", "8", "-o", ply.string()},
      (dir / "live.log").string());
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  const auto started = [&] {
    const nlohmann::json status = client.status();
    return !status["scan"].is_null() || !status["last_scan"].is_null();
  };
  while (!started() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(waitForStored(client, 1, 1));
  EXPECT_EQ(client.cancel(), 1u);
  ASSERT_EQ(live.wait(kPatience).value_or(-1), 1) << live.output();
  EXPECT_CONTAINS(live.output(), "gridscan process: scan 1 from " + daemon.control() + ", 8 views");
  EXPECT_CONTAINS(live.output(), "gridscan: scan 1 was cancelled after ");
  EXPECT_CONTAINS(live.output(), " of 8 views: no mesh written");
  EXPECT_FALSE(fs::exists(ply));

  const RunResult unknown = runGridscan(
      {"process", "--from", daemon.control(), "--scan", "99", "-o", ply.string()}, dir / "unknown");
  EXPECT_EQ(unknown.status, 1);
  EXPECT_EQ(unknown.err, "gridscan: scan 99: " + daemon.control() +
                             " has no such scan (none running, and no patch of it stored)\n");
  const RunResult bad = runGridscan(
      {"process", "--from", daemon.control(), "--scan", "1x", "-o", ply.string()}, dir / "bad");
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(bad.err, "gridscan: process: --scan '1x' is neither a scan id nor new\n");

  // In /tmp: a unix socket's path is short (108 bytes), and the test's directory is long.
  const std::string nobody = "ipc:///tmp/gridscan-nobody-" + std::to_string(::getpid());
  const RunResult none = runGridscan(
      {"process", "--from", nobody, "--timeout", "0.5", "--scan", "1", "-o", ply.string()},
      dir / "none");
  EXPECT_EQ(none.status, 1);
  EXPECT_EQ(none.err,
            "gridscan: " + nobody + ": no reply within 500 ms (is gridscand running there?)\n");
  EXPECT_FALSE(fs::exists(ply));
}

}  // namespace
}  // namespace gridscan::testing

// The `gridscan` CLI against a live gridscand: status, scan --views N, pull by id and by scan as
// .gsp (bit for bit the stored patch) and as a PLY mesh, and the errors of an unknown id and of no
// daemon.
#include <gtest/gtest.h>

#include "pipeline/geometry/triangulate.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/ply_read.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/same_bits.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

TEST(GridscanCli, StatusScanAndPullThroughTheDaemon) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  const std::vector<std::string> at = {"--endpoint", daemon.control()};
  auto run = [&](std::vector<std::string> args, const std::string& log) {
    args.insert(args.end(), at.begin(), at.end());
    return runGridscan(args, dir / log);
  };

  RunResult status = run({"status"}, "status");
  ASSERT_EQ(status.status, 0) << status.err;
  EXPECT_CONTAINS(status.out, "gridscand: idle");
  EXPECT_CONTAINS(status.out, "camera sim (320x256 Mono8, 10000 us), projector sim, stage sim");
  EXPECT_CONTAINS(status.out, "store        0 patches");

  const RunResult scan = run({"scan", "--views", "2"}, "scan");
  ASSERT_EQ(scan.status, 0) << scan.out << scan.err;
  EXPECT_CONTAINS(scan.out, "scan 1 started");
  EXPECT_CONTAINS(scan.out, "scan 1 done: patches 1 2");

  const RunResult pull =
      run({"pull", "--scan", "1", "--format", "gsp", "--out", (dir / "out").string()}, "pull");
  ASSERT_EQ(pull.status, 0) << pull.err;
  client::Client client(daemon.control());
  for (std::uint64_t id : {1u, 2u}) {
    const DepthPatch pulled = readPatchFile(dir / "out" / ("patch-" + std::to_string(id) + ".gsp"));
    const DepthPatch stored = client.get(id);
    EXPECT_TRUE(sameBits(pulled.depth(), stored.depth()));
    EXPECT_EQ(pulled.metadata(), stored.metadata());
    EXPECT_LT(compareWithTruth(pulled, 2).rms_mm, 0.1);
  }
  const RunResult ply =
      run({"pull", "2", "--format", "ply", "--out", (dir / "out").string()}, "ply");
  ASSERT_EQ(ply.status, 0) << ply.err;
  EXPECT_EQ(readPly(dir / "out" / "patch-2.ply").faces.size(),
            triangleCount(triangulate(client.get(2))));

  status = run({"status"}, "status2");
  EXPECT_CONTAINS(status.out, "last scan    1: 2 of 2 views stored");

  const RunResult unknown = run({"pull", "77"}, "unknown");
  EXPECT_EQ(unknown.status, 1);
  EXPECT_EQ(unknown.err, "gridscan: get: no patch 77 in the store [not_found]\n");
  const RunResult none = runGridscan(
      {"status", "--endpoint", "ipc://" + (dir / "nobody").string(), "--timeout", "0.5"},
      dir / "none");
  EXPECT_EQ(none.status, 1);
  EXPECT_EQ(none.err, "gridscan: ipc://" + (dir / "nobody").string() +
                          ": no reply within 500 ms (is gridscand running there?)\n");
}

// The loopback TCP endpoints beside the ipc ones: a port of * is resolved and reported in the
// status, and the CLI scans and pulls over TCP, the stream found on the same transport.
TEST(GridscanCli, ScansOverLoopbackTcp) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "", 0, true, true);
  ASSERT_TRUE(daemon.ready());
  const nlohmann::json endpoints = client::Client(daemon.control()).status()["endpoints"];
  ASSERT_EQ(endpoints["control"].size(), 2u);
  const std::string tcp = endpoints["control"][1];
  EXPECT_TRUE(tcp.starts_with("tcp://127.0.0.1:")) << tcp;
  EXPECT_NE(tcp, "tcp://127.0.0.1:*") << "the port actually bound";
  EXPECT_EQ(client::streamEndpointFor(client::Client(tcp).status(), tcp), endpoints["stream"][1]);
  const RunResult scan = runGridscan({"scan", "--endpoint", tcp}, dir / "scan");
  ASSERT_EQ(scan.status, 0) << scan.out << scan.err;
  EXPECT_CONTAINS(scan.out, "  view 0: patch 1, ");
  const RunResult pull =
      runGridscan({"pull", "1", "--endpoint", tcp, "--out", dir.string()}, dir / "pull");
  ASSERT_EQ(pull.status, 0) << pull.err;
  EXPECT_LT(compareWithTruth(readPatchFile(dir / "patch-1.gsp"), 1).rms_mm, 0.1);
}

}  // namespace
}  // namespace gridscan::testing

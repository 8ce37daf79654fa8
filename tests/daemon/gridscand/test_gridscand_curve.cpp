// gridscand with CURVE keys configured serves CURVE on its tcp:// endpoints, here loopback ones (a
// non-loopback address is not available to a test), and enforces it there: a client with a listed
// key gets its replies and the stream, a client without CURVE or with an unlisted key gets no
// reply at all, and the daemon logs the unlisted key. ipc:// stays plain. The clients are plain
// ZeroMQ sockets with the options docs/protocol.md names, as a third party would set them; then
// the `gridscan` CLI (the C++ client library) with key files: it scans and processes a scan live
// with the listed key, and is
// told of its refusal without a key or with an unlisted one as soon as ZeroMQ reports the failed
// handshake, well within a reply timeout it never waits out.
#include <gtest/gtest.h>
#include <zmq.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <zmq.hpp>

#include "pipeline/io/gsp_file.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

using nlohmann::json;

// How long a refused client waits for a reply that must not come. The refusal is a fact of the
// handshake, not of time: no reply ever comes, and this only bounds the wait.
constexpr std::chrono::milliseconds kRefusedWait{3000};

struct KeyPair {
  std::string public_key, secret_key;
};

KeyPair keyPair() {
  char public_key[41], secret_key[41];
  if (zmq_curve_keypair(public_key, secret_key) != 0) throw std::runtime_error("no CURVE");
  return {public_key, secret_key};
}

std::string tcpEndpoint(const json& endpoints) {
  for (const json& e : endpoints)
    if (e.get<std::string>().starts_with("tcp://")) return e;
  return "";
}

// A socket of `type` connected to `endpoint`, with CURVE when `server_public` is not empty.
zmq::socket_t connect(zmq::context_t& context, zmq::socket_type type, const std::string& endpoint,
                      const std::string& server_public = "", const KeyPair& client = {}) {
  zmq::socket_t socket(context, type);
  socket.set(zmq::sockopt::linger, 0);
  if (!server_public.empty()) {
    socket.set(zmq::sockopt::curve_serverkey, server_public);
    socket.set(zmq::sockopt::curve_publickey, client.public_key);
    socket.set(zmq::sockopt::curve_secretkey, client.secret_key);
  }
  socket.connect(endpoint);
  return socket;
}

// The reply to a status request on `socket` (a REQ), or null if none came within `wait`.
json status(zmq::socket_t& socket, std::chrono::milliseconds wait) {
  socket.send(zmq::str_buffer(R"({"protocol": 1, "command": "status"})"));
  zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, wait);
  if (!(item.revents & ZMQ_POLLIN)) return nullptr;
  zmq::message_t reply;
  if (!socket.recv(reply)) return nullptr;
  return json::parse(reply.to_string());
}

class GridscandCurve : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = freshTestDir();
    std::ofstream(dir_ / "server.key") << server_.secret_key << "\n";
    std::ofstream(dir_ / "clients.keys") << "# admitted\n" << allowed_.public_key << "\n";
    char server_public[41];
    ASSERT_EQ(zmq_curve_public(server_public, server_.secret_key.c_str()), 0);
    server_public_ = server_public;
    daemon_ = std::make_unique<Daemon>(dir_,
                                       "curve_secret_key = \"" + (dir_ / "server.key").string() +
                                           "\"\ncurve_client_keys = \"" +
                                           (dir_ / "clients.keys").string() + "\"\n",
                                       0, true, true);
    ASSERT_TRUE(daemon_->ready());
    local_ = std::make_unique<client::Client>(daemon_->control());  // ipc: plain
    const json s = local_->status();
    control_ = tcpEndpoint(s["endpoints"]["control"]);
    stream_ = tcpEndpoint(s["endpoints"]["stream"]);
    ASSERT_NE(control_, "");
    ASSERT_NE(stream_, "");
  }

  // Waits until the daemon's output has `text`; false if it never did within kPatience.
  bool waitForLog(const std::string& text) {
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    while (std::chrono::steady_clock::now() < deadline) {
      if (daemon_->process().output().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  std::filesystem::path dir_;
  KeyPair server_ = keyPair(), allowed_ = keyPair(), unlisted_ = keyPair();
  std::string server_public_;
  std::unique_ptr<Daemon> daemon_;
  std::unique_ptr<client::Client> local_;
  std::string control_, stream_;
  zmq::context_t context_;
};

TEST_F(GridscandCurve, AClientWithAListedKeyGetsStatusAndTheStream) {
  zmq::socket_t control =
      connect(context_, zmq::socket_type::req, control_, server_public_, allowed_);
  const json reply = status(control, kPatience);
  ASSERT_FALSE(reply.is_null()) << "no reply over CURVE";
  EXPECT_EQ(reply["status"]["state"], "idle");

  // The stream's subscriber is admitted too: it sees the events of the scans asked for. ZeroMQ's
  // slow joiner may lose the first ones, so scans go on until one's scan_done arrives.
  zmq::socket_t stream =
      connect(context_, zmq::socket_type::sub, stream_, server_public_, allowed_);
  stream.set(zmq::sockopt::subscribe, "event");
  bool done = false;
  for (int attempt = 0; attempt < 5 && !done; ++attempt) {
    const std::uint64_t id = local_->scan(1);
    ASSERT_TRUE(waitUntilIdle(*local_));
    // The scan's events were sent by now; what has not come within a second was lost, and the
    // next scan tries again.
    zmq::pollitem_t item{stream.handle(), 0, ZMQ_POLLIN, 0};
    while (!done && zmq::poll(&item, 1, std::chrono::milliseconds(1000)) > 0) {
      zmq::message_t topic, body;
      ASSERT_TRUE(stream.recv(topic));
      ASSERT_TRUE(topic.more());
      ASSERT_TRUE(stream.recv(body));
      const json event = json::parse(body.to_string());
      done = event["event"] == "scan_done" && event["scan_id"] == id;
    }
  }
  EXPECT_TRUE(done) << "no scan_done came over the CURVE stream";
}

TEST_F(GridscandCurve, AClientWithoutCurveOrWithAnUnlistedKeyGetsNoReply) {
  zmq::socket_t plain = connect(context_, zmq::socket_type::req, control_);
  EXPECT_TRUE(status(plain, kRefusedWait).is_null()) << "a client without CURVE got a reply";
  zmq::socket_t unlisted =
      connect(context_, zmq::socket_type::req, control_, server_public_, unlisted_);
  EXPECT_TRUE(status(unlisted, kRefusedWait).is_null())
      << "a client with an unlisted key got a reply";
  EXPECT_TRUE(waitForLog("gridscand: curve: refused client key " + unlisted_.public_key))
      << daemon_->process().output();

  // The daemon serves on: the listed key still gets its reply, and ipc:// is plain.
  zmq::socket_t allowed =
      connect(context_, zmq::socket_type::req, control_, server_public_, allowed_);
  EXPECT_FALSE(status(allowed, kPatience).is_null());
  EXPECT_EQ(local_->status()["state"], "idle");
}

TEST_F(GridscandCurve, TheCliScansWithKeyFilesAndIsToldOfItsRefusal) {
  std::ofstream(dir_ / "server.pub") << server_public_ << "\n";
  std::ofstream(dir_ / "allowed.key") << "# this client's secret key\n"
                                      << allowed_.secret_key << "\n";
  std::ofstream(dir_ / "unlisted.key") << unlisted_.secret_key << "\n";
  const std::vector<std::string> keys = {"--server-key", (dir_ / "server.pub").string(),
                                         "--client-key", (dir_ / "allowed.key").string()};
  auto run = [&](std::vector<std::string> args, const std::vector<std::string>& more,
                 const std::string& log) {
    args.insert(args.end(), more.begin(), more.end());
    return runGridscan(args, dir_ / log);
  };

  const RunResult scan = run({"scan", "--endpoint", control_}, keys, "scan");
  ASSERT_EQ(scan.status, 0) << scan.out << scan.err;
  EXPECT_CONTAINS(scan.out, "  view 0: patch 1, ");
  EXPECT_CONTAINS(scan.out, "scan 1 done: patches 1");
  const RunResult pull =
      run({"pull", "1", "--endpoint", control_, "--out", (dir_ / "out").string()}, keys, "pull");
  ASSERT_EQ(pull.status, 0) << pull.err;
  EXPECT_LT(compareWithTruth(readPatchFile(dir_ / "out" / "patch-1.gsp"), 1).rms_mm, 0.1);
  // The live pipeline, its control requests and its stream over CURVE.
  const RunResult process = run({"process", "--from", control_, "--scan", "new", "--views", "2",
                                 "--no-align", "-o", (dir_ / "merged.ply").string()},
                                keys, "process");
  ASSERT_EQ(process.status, 0) << process.out << process.err;
  EXPECT_CONTAINS(process.out, "gridscan process: scan 2 from " + control_ + ", 2 views");
  EXPECT_CONTAINS(process.out, "  received     2 views");

  // Refused: the reply timeout is far longer than the test may take, so the message can only come
  // from the failed handshake.
  const std::vector<std::string> patient = {"--timeout", "3600"};
  const RunResult plain = run({"status", "--endpoint", control_}, patient, "plain");
  EXPECT_EQ(plain.status, 1);
  // The daemon may close the connection before the client has read its greeting: then ZeroMQ
  // reports a failed write, not the mechanism mismatch, and the message says so.
  EXPECT_TRUE(plain.err.starts_with("gridscan: " + control_ + ": refused in the handshake: "))
      << plain.err;
  EXPECT_CONTAINS(plain.err, "CURVE");
  EXPECT_TRUE(plain.err.ends_with(": give it the daemon's public key and a client key pair\n"))
      << plain.err;
  std::vector<std::string> unlisted = patient;
  unlisted.insert(unlisted.end(), {"--server-key", (dir_ / "server.pub").string(), "--client-key",
                                   (dir_ / "unlisted.key").string()});
  const RunResult refused = run({"status", "--endpoint", control_}, unlisted, "unlisted");
  EXPECT_EQ(refused.status, 1);
  EXPECT_EQ(refused.err, "gridscan: " + control_ +
                             ": refused in the handshake: the daemon refused this client's CURVE "
                             "key (status 400): its public key is not in the daemon's "
                             "server.curve_client_keys\n");

  // Bad key files and options: one line naming the file or option, before anything is sent.
  std::ofstream(dir_ / "bad.key") << "# a comment\nnot a key\n";
  const RunResult bad =
      run({"status", "--endpoint", control_, "--server-key", (dir_ / "server.pub").string(),
           "--client-key", (dir_ / "bad.key").string()},
          {}, "bad");
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(bad.err, "gridscan: " + (dir_ / "bad.key").string() +
                         ":2: not a CURVE key (40 characters of Z85, as zmq_curve_keypair "
                         "makes)\n");
  const RunResult missing =
      run({"status", "--endpoint", control_, "--server-key", (dir_ / "nowhere.pub").string(),
           "--client-key", (dir_ / "allowed.key").string()},
          {}, "missing");
  EXPECT_EQ(missing.status, 1);
  EXPECT_CONTAINS(missing.err, "gridscan: " + (dir_ / "nowhere.pub").string() + ": ");
  const RunResult half =
      run({"status", "--endpoint", control_, "--server-key", (dir_ / "server.pub").string()}, {},
          "half");
  EXPECT_EQ(half.status, 1);
  EXPECT_EQ(half.err,
            "gridscan: --server-key needs --client-key too: CURVE takes the daemon's public key "
            "and this client's secret key\n");
  const RunResult ipc = run({"status", "--endpoint", daemon_->control()}, keys, "ipc");
  EXPECT_EQ(ipc.status, 1);
  EXPECT_EQ(ipc.err, "gridscan: " + daemon_->control() +
                         ": CURVE keys are for tcp:// endpoints; gridscand serves ipc:// without "
                         "CURVE\n");
}

}  // namespace
}  // namespace gridscan::testing

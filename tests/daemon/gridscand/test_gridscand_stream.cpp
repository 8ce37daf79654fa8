// gridscand's stream encoding (server.stream_encoding, docs/config.md): with the default, "auto",
// on ipc:// and loopback TCP a streamed patch's header lists raw channels, and they decode to the
// stored patch (`get`) bit for bit; with "zstd" the stream sends the store's zstd channels. The
// store keeps zstd either way. The subscriber is a plain ZeroMQ SUB, so that the test sees the
// header as sent.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <zmq.hpp>

#include "daemon/server/protocol.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/gsp_format.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/error_text.h"
#include "tests/support/same_bits.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

using nlohmann::json;

// One-view scans, each waited for on the stream until its scan_done, until a patch message came
// (the first scans may go out before the subscription reached the daemon: ZeroMQ's slow joiner).
// The patch message's frames after the topic; empty if none came.
std::vector<zmq::message_t> streamedPatch(client::Client& daemon, const std::string& endpoint) {
  zmq::context_t context;
  zmq::socket_t stream(context, zmq::socket_type::sub);
  stream.set(zmq::sockopt::linger, 0);
  stream.set(zmq::sockopt::subscribe, "");
  stream.connect(endpoint);
  for (int attempt = 0; attempt < 5; ++attempt) {
    const std::uint64_t scan = daemon.scan(1);
    std::vector<zmq::message_t> patch;
    for (bool done = false; !done;) {
      zmq::pollitem_t item{stream.handle(), 0, ZMQ_POLLIN, 0};
      if (zmq::poll(&item, 1, kPatience) == 0) {
        ADD_FAILURE() << "no stream message within " << kPatience.count() << " ms";
        return {};
      }
      std::vector<zmq::message_t> frames;
      for (bool more = true; more;) {
        zmq::message_t frame;
        EXPECT_TRUE(stream.recv(frame));
        more = frame.more();
        frames.push_back(std::move(frame));
      }
      if (frames[0].to_string_view() == protocol::kPatchTopic) {
        patch = std::move(frames);
        patch.erase(patch.begin());
      } else {
        const json event = json::parse(frames.at(1).to_string());
        done = event["event"] == "scan_done" && event["scan_id"] == scan;
      }
    }
    if (!patch.empty()) return patch;
  }
  ADD_FAILURE() << "5 scans and no patch on the stream";
  return {};
}

// A streamed patch as sent, and its .gsp file in the spool as stored.
struct Streamed {
  EncodedPatch sent;
  EncodedPatch stored;
};

// Checks that the streamed patch decodes to the stored one (`get`) bit for bit.
std::optional<Streamed> checkStreamed(client::Client& daemon, const Daemon& process,
                                      const std::string& endpoint) {
  std::vector<zmq::message_t> frames = streamedPatch(daemon, endpoint);
  if (frames.empty()) return std::nullopt;
  Streamed s;
  s.sent.header = frames[0].to_string();
  std::vector<std::span<const std::uint8_t>> channels;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const auto* bytes = frames[i].data<std::uint8_t>();
    s.sent.channels.emplace_back(bytes, bytes + frames[i].size());
  }
  for (const auto& c : s.sent.channels) channels.emplace_back(c);
  const GspHeader header = parseGspHeader(s.sent.header, "stream");
  const DepthPatch live = decodePatch(header, channels, "stream");
  const std::uint64_t id = header.metadata.patch_id;
  const DepthPatch stored = daemon.get(id);
  expectSameBits(live.depth(), stored.depth(), "depth");
  EXPECT_TRUE(live.confidence() && sameBits(*live.confidence(), *stored.confidence()));
  EXPECT_TRUE(live.texture() && sameBits(*live.texture(), *stored.texture()));
  EXPECT_EQ(live.metadata(), stored.metadata());
  EXPECT_TRUE(live.pose().matrix() == stored.pose().matrix());
  char name[32];
  std::snprintf(name, sizeof name, "%012llu.gsp", static_cast<unsigned long long>(id));
  s.stored = readEncodedPatchFile(process.spool() / name);
  return s;
}

// The header's channel encodings, in order.
std::vector<GspChannel::Encoding> encodings(const EncodedPatch& patch) {
  std::vector<GspChannel::Encoding> out;
  for (const GspChannel& c : parseGspHeader(patch.header, "patch").channels)
    out.push_back(c.encoding);
  return out;
}

constexpr auto kRaw = GspChannel::Encoding::Raw;
constexpr auto kZstd = GspChannel::Encoding::Zstd;

TEST(GridscandStream, OnIpcAndLoopbackTheDefaultStreamsRawChannelsThatDecodeAsStored) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "", 0, true, /*tcp=*/true);
  ASSERT_TRUE(daemon.ready());
  EXPECT_CONTAINS(daemon.process().output(), "(raw channels)");
  client::Client client(daemon.control());
  for (const std::string transport : {"ipc://", "tcp://"}) {
    SCOPED_TRACE(transport);
    const std::optional<Streamed> s =
        checkStreamed(client, daemon, client::streamEndpointFor(client.status(), transport));
    ASSERT_TRUE(s);
    EXPECT_EQ(encodings(s->sent), (std::vector{kRaw, kRaw, kRaw}))
        << "depth, confidence and texture";
    EXPECT_EQ(encodings(s->stored), (std::vector{kZstd, kZstd, kZstd})) << "the store's zstd";
  }
  EXPECT_EQ(client.request({{"command", "config"}})["config"]["server"]["stream_encoding"], "raw");
}

TEST(GridscandStream, WithZstdTheStreamSendsTheStoresChannels) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "stream_encoding = \"zstd\"\n");  // appended to the config's [server]
  ASSERT_TRUE(daemon.ready());
  EXPECT_CONTAINS(daemon.process().output(), "(zstd channels)");
  client::Client client(daemon.control());
  const std::optional<Streamed> s = checkStreamed(client, daemon, daemon.stream());
  ASSERT_TRUE(s);
  EXPECT_EQ(encodings(s->sent), (std::vector{kZstd, kZstd, kZstd}));
  EXPECT_EQ(s->sent.header, s->stored.header) << "the stored file's bytes, as they are";
  EXPECT_TRUE(s->sent.channels == s->stored.channels);
}

TEST(GridscandStream, ABadStreamEncodingIsRefusedNamingTheFileLineAndKey) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "stream_encoding = \"fast\"\n", 0, false);
  EXPECT_FALSE(daemon.ready());
  EXPECT_EQ(daemon.process().wait(kPatience), 1);
  EXPECT_CONTAINS(daemon.process().output(),
                  "gridscand: " + daemon.config().string() +
                      ":8: server.stream_encoding: 'fast' is not an encoding (auto, raw or zstd)");
}

}  // namespace
}  // namespace gridscan::testing

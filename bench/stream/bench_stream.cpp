// Bench suite `stream` (issue 16): the stream socket.
//
// Throughput and latency run in this one process, through the daemon's own StreamPublisher (its
// PUB socket, high-water mark 16) and the C++ client's Subscriber, over tcp://127.0.0.1, with a
// real 1280x1024 patch: the part scene's view 0 rendered and decoded as gridscand decodes it, then
// encoded as gridscand streams it on loopback TCP (server.stream_encoding "auto": raw channels,
// while its store keeps zstd), so the messages are byte for byte the daemon's. The daemon itself
// cannot serve these two: it makes a patch a second at most (the camera), and its headers carry
// the acquisition's start, not the moment a patch is ready. The peer is a plain
// ZeroMQ PUB and SUB sending the same multipart messages over the same transport, its SUB taking
// the frames and nothing more. A third pair, the StreamPublisher to a plain SUB, splits what the
// client's decoding (checksums, the raw channels' copy, the DepthPatch) costs from what the socket
// costs.
// - Throughput: 40 patches, at most 4 ahead of the reader (below every high-water mark, so nothing
//   is dropped and the time is the transfer's), from the first send until the reader has the last.
// - Latency: one patch at a time, from the call of publishPatch (the moment the daemon's decode
//   thread hands the stored patch to the publisher: "patch ready") until the reader has it
//   (Subscriber::next returned the checked DepthPatch: "client received").
// The three pairs take turns, round after round, fresh sockets each round.
//
// Subscribers: a real gridscand streaming from a gridscan-simcam (as `make demo` runs them), a
// scan of 16 views with no subscriber and one with 8, taking turns, twice. The 8 are processes of
// this program (`bench_stream --subscriber ENDPOINT`): 7 read everything, one is stopped
// (SIGSTOP) once connected, so that it reads nothing and its socket's buffers fill as a hung
// client's do; it is resumed after the scan to count what it had been sent.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <vector>
#include <zmq.hpp>

#include "bench/camera/simcam_stream.h"
#include "bench/daemon/daemon_process.h"
#include "bench/report.h"
#include "bench/timing.h"
#include "clients/client/client.h"
#include "daemon/config/daemon_config.h"
#include "daemon/server/protocol.h"
#include "daemon/server/stream_publisher.h"
#include "pipeline/decode/fringe_decoder.h"
#include "pipeline/io/gsp_format.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "sim/frame_set_render.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"
#include "tests/support/child_process.h"

namespace gridscan::bench {
namespace {

using Clock = std::chrono::steady_clock;
using testing::ChildProcess;

constexpr int kRounds = 3;
constexpr int kThroughputPatches = 40;
constexpr int kWindow = 4;  // patches in flight in the throughput runs
constexpr int kLatencyPatches = 30;
constexpr double kLatencyGoalMs = 5;
constexpr double kThroughputGoal = 0.8;  // of the plain ZeroMQ transfer
constexpr int kSubscribers = 8;
constexpr int kScanViews = 16;
constexpr int kScanRounds = 2;
constexpr double kRateGoal = 0.95;  // "unchanged", read as within 5%
constexpr auto kReceiveTimeout = std::chrono::seconds(10);
constexpr const char* kEndpoint = "tcp://127.0.0.1:*";  // every in-process pair's

// ---- In-process: a publisher and one subscriber over loopback TCP ----

// One round's pair of sockets. publish() sends a patch message, ping() a small event (until the
// subscription has reached the publisher: ZeroMQ's slow joiner), receive() takes one message and
// says whether it was a patch.
class Link {
 public:
  virtual ~Link() = default;
  virtual void publish(const EncodedPatch& patch) = 0;
  virtual void ping() = 0;
  virtual bool receive() = 0;
};

std::size_t wireBytes(const EncodedPatch& patch) {
  std::size_t bytes = protocol::kPatchTopic.size() + patch.header.size();
  for (const auto& c : patch.channels) bytes += c.size();
  return bytes;
}

// A plain SUB that takes every frame of a message and nothing more.
class PlainSubscriber {
 public:
  explicit PlainSubscriber(const std::string& endpoint) : socket_(context_, zmq::socket_type::sub) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::subscribe, "");
    socket_.connect(endpoint);
  }
  bool receive() {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, std::chrono::milliseconds(kReceiveTimeout)) == 0)
      throw std::runtime_error("a plain SUB received nothing for 10 s");
    zmq::message_t frame;
    bool patch = false, first = true;
    do {
      if (!socket_.recv(frame)) throw std::runtime_error("a plain SUB's recv failed");
      if (first) patch = frame.to_string_view() == protocol::kPatchTopic;
      first = false;
    } while (frame.more());
    return patch;
  }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
};

// The daemon's publisher and the C++ client's Subscriber (or, `plain_reader`, a plain SUB).
class OursLink final : public Link {
 public:
  explicit OursLink(bool plain_reader)
      : publisher_(context_, {kEndpoint}), endpoint_(publisher_.endpoints().at(0)) {
    if (plain_reader)
      plain_ = std::make_unique<PlainSubscriber>(endpoint_);
    else
      client_ = std::make_unique<client::Subscriber>(endpoint_);
  }
  void publish(const EncodedPatch& patch) override { publisher_.publishPatch(patch); }
  void ping() override { publisher_.publishEvent({{"event", "bench_ping"}}); }
  bool receive() override {
    if (plain_) return plain_->receive();
    const auto message = client_->next(kReceiveTimeout);
    if (!message) throw std::runtime_error(endpoint_ + ": the client received nothing for 10 s");
    return std::holds_alternative<DepthPatch>(*message);
  }

 private:
  zmq::context_t context_;
  daemon::StreamPublisher publisher_;
  std::string endpoint_;
  std::unique_ptr<client::Subscriber> client_;
  std::unique_ptr<PlainSubscriber> plain_;
};

// A plain PUB, set as the daemon's (the same high-water mark), sending the same frames.
class PlainLink final : public Link {
 public:
  PlainLink() : socket_(context_, zmq::socket_type::pub) {
    socket_.set(zmq::sockopt::sndhwm, daemon::StreamPublisher::kHighWaterMark);
    socket_.set(zmq::sockopt::linger, 0);
    socket_.bind(kEndpoint);
    subscriber_ = std::make_unique<PlainSubscriber>(socket_.get(zmq::sockopt::last_endpoint));
  }
  void publish(const EncodedPatch& patch) override {
    socket_.send(zmq::buffer(protocol::kPatchTopic), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(patch.header), zmq::send_flags::sndmore);
    for (std::size_t i = 0; i < patch.channels.size(); ++i)
      socket_.send(zmq::buffer(patch.channels[i]), i + 1 < patch.channels.size()
                                                       ? zmq::send_flags::sndmore
                                                       : zmq::send_flags::none);
  }
  void ping() override {
    socket_.send(zmq::buffer(protocol::kEventTopic), zmq::send_flags::sndmore);
    socket_.send(zmq::str_buffer("{}"), zmq::send_flags::none);
  }
  bool receive() override { return subscriber_->receive(); }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::unique_ptr<PlainSubscriber> subscriber_;
};

struct Transfer {
  double seconds = 0;                // first send to last patch received
  std::vector<double> latencies_ms;  // each patch's send call to its receipt
};

// `count` patches, at most `window` ahead of the reader thread.
Transfer transfer(Link& link, const EncodedPatch& patch, int count, int window) {
  std::atomic<bool> joined{false};
  std::atomic<int> received{0};
  std::vector<Clock::time_point> sent_at(static_cast<std::size_t>(count));
  std::vector<Clock::time_point> received_at(static_cast<std::size_t>(count));
  std::exception_ptr failure;
  std::thread reader([&] {
    try {
      link.receive();  // the first ping: the subscription has reached the publisher
      joined = true;
      for (int n = 0; n < count;)
        if (link.receive()) {
          received_at[std::size_t(n)] = Clock::now();
          received.store(++n);
          received.notify_one();
        }
    } catch (...) {
      failure = std::current_exception();
      joined = true;
      received.store(count);
      received.notify_one();
    }
  });
  const auto join_deadline = Clock::now() + kReceiveTimeout;
  while (!joined && Clock::now() < join_deadline) {
    link.ping();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (int i = 0; i < count && !failure; ++i) {
    for (int r = received.load(); i - r >= window; r = received.load()) received.wait(r);
    sent_at[std::size_t(i)] = Clock::now();
    link.publish(patch);
  }
  reader.join();
  if (failure) std::rethrow_exception(failure);
  Transfer t;
  t.seconds = std::chrono::duration<double>(received_at.back() - sent_at.front()).count();
  for (int i = 0; i < count; ++i)
    t.latencies_ms.push_back(std::chrono::duration<double, std::milli>(received_at[std::size_t(i)] -
                                                                       sent_at[std::size_t(i)])
                                 .count());
  return t;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(p * double(v.size())))];
}

// The daemon's message for one view: the part scene's view 0 on the default 1280x1024 rig, the
// default sequence, decoded as gridscand does and encoded as it streams on this transport.
EncodedPatch daemonPatch(std::string& description) {
  const sim::RigSpec rig;
  const PatternSequence sequence = PatternSequence::parse("het:steps=4;periods=20,22,24;gamma=2.2");
  const sim::ViewRenderer view(rig, sim::namedScene("part"), 0);
  const FrameSet frames = sim::renderFrameSet(view, sequence, 1);
  DepthPatch patch = FringeDecoder(rig.model(), sequence).decode(frames);
  patch.metadata().patch_id = 1;
  patch.metadata().scan_id = 1;
  const bool raw = daemon::streamEncodingFor({kEndpoint}) == daemon::StreamEncoding::Raw;
  EncodedPatch encoded = encodePatch(patch, {.compress = !raw});
  std::size_t payload = 0;
  for (const auto& c : encoded.channels) payload += c.size();
  description = format(
      "a %dx%d patch of the part scene, view 0, decoded from the default sequence: %zu channels "
      "%s (what gridscand streams on tcp://127.0.0.1 with server.stream_encoding auto; its store "
      "keeps zstd), %.2f MB of payload for %.2f MB decoded, %zu B header",
      patch.width(), patch.height(), encoded.channels.size(), raw ? "raw" : "zstd",
      double(payload) / 1e6,
      double(patch.depth().size()) * 4 * double(encoded.channels.size()) / 1e6,
      encoded.header.size());
  return encoded;
}

void inProcess(Report& report) {
  std::string patch_text;
  const EncodedPatch patch = daemonPatch(patch_text);
  const double mb = double(wireBytes(patch)) / 1e6;
  std::printf("stream: %s\n", patch_text.c_str());

  enum { kOurs, kPublisherOnly, kPlain, kPairs };
  auto make = [](int which) -> std::unique_ptr<Link> {
    if (which == kPlain) return std::make_unique<PlainLink>();
    return std::make_unique<OursLink>(which == kPublisherOnly);
  };
  std::vector<double> rate[kPairs];
  std::vector<double> latency[kPairs];
  for (int round = 0; round < kRounds; ++round)
    for (int which = 0; which < kPairs; ++which) {
      {
        const auto link = make(which);
        const Transfer t = transfer(*link, patch, kThroughputPatches, kWindow);
        rate[which].push_back(kThroughputPatches * mb / t.seconds);
      }
      const auto link = make(which);
      const Transfer t = transfer(*link, patch, kLatencyPatches, 1);
      latency[which].insert(latency[which].end(), t.latencies_ms.begin(), t.latencies_ms.end());
    }

  const double ours = median(rate[kOurs]), plain = median(rate[kPlain]);
  const double publisher_only = median(rate[kPublisherOnly]);
  const std::string common = format(
      "%s; tcp://127.0.0.1, one process, reader on its own thread; %u cores shared with whatever "
      "else runs (a loaded 2-core box)",
      patch_text.c_str(), std::thread::hardware_concurrency());
  report.add(
      {"throughput to one client", ours, "MB/s", "plain ZeroMQ PUB/SUB", plain,
       format("StreamPublisher to client::Subscriber (each patch decoded: checksums, "
              "channels); median of %d rounds of %d patches, %d in flight; %.1f patches/s "
              "against %.1f; higher is better, a ratio above 1 favours the peer. Goal: at "
              "least %.0f%% of the peer: %.0f%%, %s; %s",
              kRounds, kThroughputPatches, kWindow, ours / mb, plain / mb, 100 * kThroughputGoal,
              100 * ours / plain, goal(ours >= kThroughputGoal * plain).c_str(), common.c_str())});
  report.add({"throughput, publisher to a plain SUB", publisher_only, "MB/s",
              "plain ZeroMQ PUB/SUB", plain,
              format("StreamPublisher to a SUB that takes the frames only, as the peer's does: "
                     "the socket's part of the row above without the client's decoding; %.0f%% "
                     "of the peer",
                     100 * publisher_only / plain)});

  const auto latencyRow = [&](int which, const char* name, const std::string& what) {
    const double med = median(latency[which]), p95 = percentile(latency[which], 0.95);
    const double peer_med = median(latency[kPlain]);
    report.add(
        {name, med, "ms", "plain ZeroMQ PUB/SUB", peer_med,
         format("%s; median of %zu patches sent one at a time (%d rounds), 95th "
                "percentile %.2f ms, max %.2f ms (peer: %.2f, %.2f). Goal: at most %.0f ms "
                "for a 1280x1024 float32 patch: median %s, 95th percentile %s",
                what.c_str(), latency[which].size(), kRounds, p95,
                *std::max_element(latency[which].begin(), latency[which].end()),
                percentile(latency[kPlain], 0.95),
                *std::max_element(latency[kPlain].begin(), latency[kPlain].end()), kLatencyGoalMs,
                goal(med <= kLatencyGoalMs).c_str(), goal(p95 <= kLatencyGoalMs).c_str())});
  };
  latencyRow(kOurs, "latency, patch ready to client received",
             "from the call of StreamPublisher::publishPatch (the daemon's decode thread hands "
             "it the stored patch; the header has no such time, so measured in-process) until "
             "client::Subscriber::next returned the checked DepthPatch");
  latencyRow(kPublisherOnly, "latency, patch ready to frames received",
             "the same publisher, until a plain SUB has every frame (no decoding)");

  // What the client does with the frames once they are in: decodePatch as client::Subscriber
  // calls it (checksums, the channels, the valid count), its camera model held as the Subscriber
  // holds it.
  std::vector<std::span<const std::uint8_t>> payloads;
  for (const auto& c : patch.channels) payloads.emplace_back(c.data(), c.size());
  DepthPatch held = decodePatch(patch.header, payloads, "bench");
  const Timing decode = interleaved(
      kLatencyPatches, {[&] { held = decodePatch(patch.header, payloads, "bench"); }})[0];
  report.add({"client decoding of one patch", decode.wall_ms, "ms", "", std::nullopt,
              format("decodePatch of the same message in memory, no socket: the part of the "
                     "client's latency above that is not the transfer; median of %d, %.1f ms of "
                     "CPU",
                     kLatencyPatches, decode.cpu_ms)});
}

// ---- A real gridscand with 0 and with 8 subscribers ----

// What a subscriber process printed at its end.
struct Counts {
  long long patches = -1, events = -1;
};

Counts countsOf(const std::string& output) {
  Counts c;
  const std::size_t at = output.rfind("subscriber: received ");
  if (at == std::string::npos ||
      std::sscanf(output.c_str() + at, "subscriber: received %lld patches, %lld events", &c.patches,
                  &c.events) != 2)
    throw std::runtime_error("a subscriber printed no counts:\n" + output);
  return c;
}

void waitFor(ChildProcess& process, const std::string& text, const char* what) {
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (process.output().find(text) == std::string::npos) {
    if (!process.running() || Clock::now() > deadline)
      throw std::runtime_error(std::string(what) + " did not start:\n" + process.output());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void withDaemon(Report& report, const std::filesystem::path& logs) {
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string scene = "part:views=" + std::to_string(kScanViews);
  const AddressLock lock;
  const auto simcam = startSimcam(GRIDSCAN_BENCH_SIMCAM, {"--serial", "BENCH", "--scene", scene},
                                  (logs / "simcam.log").string());
  DaemonProcess daemon(GRIDSCAN_BENCH_GRIDSCAND, logs / "daemon", {.scene = scene});

  std::vector<double> rate0, rate8;
  double views0 = 0, seconds0 = 0, views8 = 0, seconds8 = 0;
  std::vector<std::string> failures0, failures8;  // scans that failed, without and with subscribers
  long long published = 0, patches = 0, reader_drops = 0, stopped_drops = 0;
  long long reader_event_drops = 0, stopped_event_drops = 0, messages = 0;
  for (int round = 0; round < kScanRounds; ++round) {
    const TimedScan alone = timedScan(daemon.control(), kScanViews);
    rate0.push_back(alone.stored / alone.seconds);
    views0 += alone.stored, seconds0 += alone.seconds;
    if (!alone.error.empty()) failures0.push_back(alone.error);

    std::vector<std::unique_ptr<ChildProcess>> subscribers;
    for (int i = 0; i < kSubscribers; ++i) {
      subscribers.push_back(std::make_unique<ChildProcess>(
          self, std::vector<std::string>{"--subscriber", daemon.streamEndpoint()},
          (logs / format("subscriber-%d-%d.log", round, i)).string()));
      waitFor(*subscribers.back(), "subscriber: connected", "a subscriber");
    }
    // The subscriptions travel to the daemon after connect (ZeroMQ's slow joiner).
    std::this_thread::sleep_for(std::chrono::seconds(1));
    ChildProcess& stopped = *subscribers.back();
    if (kill(stopped.pid(), SIGSTOP) != 0) throw std::runtime_error("cannot stop a subscriber");
    const TimedScan loaded = timedScan(daemon.control(), kScanViews);
    rate8.push_back(loaded.stored / loaded.seconds);
    views8 += loaded.stored, seconds8 += loaded.seconds;
    if (!loaded.error.empty()) failures8.push_back(loaded.error);
    kill(stopped.pid(), SIGCONT);
    // Time for the resumed one to take what its socket had queued, and for the readers to finish.
    std::this_thread::sleep_for(std::chrono::seconds(5));

    const long long events = (long long)(loaded.published) - loaded.stored;
    published += (long long)loaded.published;
    patches += loaded.stored;
    for (int i = 0; i < kSubscribers; ++i) {
      subscribers[std::size_t(i)]->stop();
      const Counts c = countsOf(subscribers[std::size_t(i)]->output());
      const bool is_stopped = i == kSubscribers - 1;
      (is_stopped ? stopped_drops : reader_drops) += loaded.stored - c.patches;
      (is_stopped ? stopped_event_drops : reader_event_drops) += events - c.events;
      messages += c.patches + c.events;
    }
  }
  daemon.stop();

  const double r0 = views0 / seconds0, r8 = views8 / seconds8;
  const std::string rig = format(
      "gridscand (as make demo runs it: gridscan-simcam on 127.0.0.1 through Aravis, the "
      "simcam's projector, the sim stage) scanning %d views of %s at 1280x1024, 12 patterns a "
      "view, stream on tcp://127.0.0.1 (raw channels: server.stream_encoding auto); %d scans "
      "with and %d without subscribers, taking turns; views/s from the scan request until status "
      "says it ended; a loaded %u-core box shared by simcam, daemon and subscribers",
      kScanViews, scene.c_str(), kScanRounds, kScanRounds, std::thread::hardware_concurrency());
  std::string failed;
  for (const std::string& f : failures0) failed += "; without subscribers, " + f;
  for (const std::string& f : failures8) failed += "; with 8 subscribers, " + f;
  const bool met = r8 >= kRateGoal * r0 && failures8.empty();
  report.add({"acquisition rate with 8 subscribers", r8, "views/s", "no subscriber, same run", r0,
              format("views stored over time, all scans of each kind; each scan's rate with 8: "
                     "%s; without: %s; scans that failed: %zu of %d with 8, %zu of %d "
                     "without%s. Goal: unchanged (at least %.0f%% of the rate without, every "
                     "scan whole): %.0f%%, %s; %s",
                     listed(rate8).c_str(), listed(rate0).c_str(), failures8.size(), kScanRounds,
                     failures0.size(), kScanRounds, failed.c_str(), 100 * kRateGoal, 100 * r8 / r0,
                     goal(met).c_str(), rig.c_str())});
  report.add(
      {"patches dropped, the subscriber that never reads", double(stopped_drops), "patches", "",
       std::nullopt,
       format("of %lld published in the 8-subscriber scans (and %lld of their events); "
              "the subscriber is a process stopped with SIGSTOP once connected, resumed "
              "after the scan to count what had been queued for it. ZeroMQ counts no "
              "drops: the daemon's counter is status \"published\" (%lld messages in "
              "those scans), and a drop is a message published that the subscriber never "
              "got. The PUB's high-water mark is %d messages a subscriber (ZMQ_SNDHWM); "
              "beyond it, and beyond what the TCP buffers hold, ZeroMQ drops for that "
              "subscriber alone",
              patches, stopped_event_drops, published, daemon::StreamPublisher::kHighWaterMark)});
  report.add({"patches dropped, the 7 subscribers that read", double(reader_drops), "patches", "",
              std::nullopt,
              format("summed over the 7 (each got %lld patches published), %lld events dropped; "
                     "each decodes every patch with the C++ client (client::Subscriber); %lld "
                     "messages received by the 8 in all",
                     patches, reader_event_drops, messages)});
}

int run(const char* out_path) {
  const std::filesystem::path logs = std::filesystem::path(out_path).parent_path() / "stream-logs";
  std::filesystem::remove_all(logs);
  std::filesystem::create_directories(logs);
  Report report("stream");
  inProcess(report);
  withDaemon(report, logs);
  report.write(out_path);
  return 0;
}

// ---- `bench_stream --subscriber ENDPOINT`: one of the 8 subscribers ----

volatile sig_atomic_t stop_requested = 0;

int subscribe(const std::string& endpoint) {
  struct sigaction action {};
  action.sa_handler = [](int) { stop_requested = 1; };
  sigaction(SIGTERM, &action, nullptr);  // no SA_RESTART: the poll returns
  client::Subscriber stream(endpoint);
  std::printf("subscriber: connected to %s\n", endpoint.c_str());
  std::fflush(stdout);
  long long patches = 0, events = 0;
  while (!stop_requested) {
    try {
      const auto message = stream.next(std::chrono::milliseconds(200));
      if (!message) continue;
      if (std::holds_alternative<DepthPatch>(*message))
        ++patches;
      else
        ++events;
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) throw;
    }
  }
  std::printf("subscriber: received %lld patches, %lld events\n", patches, events);
  return 0;
}

}  // namespace
}  // namespace gridscan::bench

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--subscriber") {
    try {
      return gridscan::bench::subscribe(argv[2]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_stream --subscriber: %s\n", e.what());
      return 1;
    }
  }
  return gridscan::bench::suiteMain(argc, argv, "bench_stream", gridscan::bench::run);
}

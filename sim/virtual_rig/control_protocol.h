// The control protocol of a virtual rig in another process (gridscan-simcam): how a simulated
// projector tells it which pattern and which view are current. One UDP datagram of ASCII text per
// request, one reply datagram per request, on the simcam's address at kDefaultPort:
//
//   <seq> load <sequence text>       load a PatternSequence (its text form); the screen goes dark
//   <seq> show <pattern|dark> <view> pattern k of the loaded sequence, or dark, on view v
//   <seq> run <exposure_us> <period_us> <view>
//                                    run the loaded sequence once on the simcam's clock, pulsing
//                                    its camera's trigger line at each pattern; dark after it
//   <seq> status                     what is shown
//   reply: <seq> ok [<status>]  |  <seq> error <message>
//
// <seq> is the client's request number, echoed so a late reply to a retried request is told
// apart. load and show are idempotent (run is not: a resent run restarts the run), so a client may
// resend them when a reply is lost. The reply is sent after the state changed, so a frame triggered
// after it shows the new pattern. docs/simcam.md says why UDP and not GenICam registers.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace gridscan::sim::control {

// GVCP is 3956; the control port is the next one, on the same address.
constexpr int kDefaultPort = 3957;
constexpr std::size_t kMaxDatagram = 8192;

struct Request {
  enum class Command { kLoad, kShow, kRun, kStatus };
  std::uint32_t seq = 0;
  Command command = Command::kStatus;
  std::string sequence;          // kLoad: the PatternSequence text form
  std::optional<int> pattern;    // kShow: std::nullopt for dark
  int view = 0;                  // kShow, kRun
  std::int64_t exposure_us = 0;  // kRun
  std::int64_t period_us = 0;    // kRun
};

struct Reply {
  std::uint32_t seq = 0;
  bool ok = false;
  std::string text;  // ok: the status, if any; error: the message
};

std::string formatRequest(const Request& request);
// Throws gridscan::Error quoting the datagram and saying what is wrong.
Request parseRequest(std::string_view datagram);
// The request number a datagram starts with, 0 when it has none: so even a malformed request gets
// an error reply its sender recognises.
std::uint32_t requestNumber(std::string_view datagram);
std::string formatReply(const Reply& reply);
Reply parseReply(std::string_view datagram);

}  // namespace gridscan::sim::control

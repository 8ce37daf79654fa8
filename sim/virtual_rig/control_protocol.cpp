#include "sim/virtual_rig/control_protocol.h"

#include <charconv>

#include "pipeline/core/error.h"

namespace gridscan::sim::control {
namespace {

[[noreturn]] void fail(std::string_view datagram, const std::string& what) {
  throw Error("simcam control message '" + std::string(datagram.substr(0, 200)) + "': " + what);
}

// Splits off the next space-separated word of `rest`.
std::string_view word(std::string_view& rest) {
  const std::size_t start = rest.find_first_not_of(' ');
  if (start == std::string_view::npos) {
    rest = {};
    return {};
  }
  rest.remove_prefix(start);
  const std::size_t end = rest.find(' ');
  const std::string_view w = rest.substr(0, end);
  rest.remove_prefix(end == std::string_view::npos ? rest.size() : end);
  return w;
}

template <typename T>
bool number(std::string_view text, T& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && !text.empty();
}

std::uint32_t sequenceNumber(std::string_view datagram, std::string_view& rest) {
  std::uint32_t seq = 0;
  if (!number(word(rest), seq)) fail(datagram, "it does not start with a request number");
  return seq;
}

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
    text.remove_suffix(1);
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  return text;
}

}  // namespace

std::string formatRequest(const Request& r) {
  std::string out = std::to_string(r.seq) + " ";
  switch (r.command) {
    case Request::Command::kLoad:
      return out + "load " + r.sequence;
    case Request::Command::kShow:
      return out + "show " + (r.pattern ? std::to_string(*r.pattern) : "dark") + " " +
             std::to_string(r.view);
    case Request::Command::kRun:
      return out + "run " + std::to_string(r.exposure_us) + " " + std::to_string(r.period_us) +
             " " + std::to_string(r.view);
    case Request::Command::kStatus:
      return out + "status";
  }
  return out;
}

Request parseRequest(std::string_view datagram) {
  std::string_view rest = trimmed(datagram);
  Request r;
  r.seq = sequenceNumber(datagram, rest);
  const std::string_view command = word(rest);
  if (command == "load") {
    r.command = Request::Command::kLoad;
    r.sequence = std::string(trimmed(rest));
    if (r.sequence.empty()) fail(datagram, "load needs a pattern sequence");
  } else if (command == "show") {
    r.command = Request::Command::kShow;
    const std::string_view pattern = word(rest);
    if (pattern != "dark") {
      int k = 0;
      if (!number(pattern, k) || k < 0) fail(datagram, "show needs a pattern index or 'dark'");
      r.pattern = k;
    }
    if (!number(word(rest), r.view) || r.view < 0) fail(datagram, "show needs a view number");
    if (!trimmed(rest).empty()) fail(datagram, "show takes two arguments");
  } else if (command == "run") {
    r.command = Request::Command::kRun;
    if (!number(word(rest), r.exposure_us) || r.exposure_us <= 0)
      fail(datagram, "run needs a positive exposure in microseconds");
    if (!number(word(rest), r.period_us) || r.period_us <= 0)
      fail(datagram, "run needs a positive period in microseconds");
    if (r.exposure_us > r.period_us) fail(datagram, "run's exposure is longer than its period");
    if (!number(word(rest), r.view) || r.view < 0) fail(datagram, "run needs a view number");
    if (!trimmed(rest).empty()) fail(datagram, "run takes three arguments");
  } else if (command == "status") {
    r.command = Request::Command::kStatus;
    if (!trimmed(rest).empty()) fail(datagram, "status takes no arguments");
  } else {
    fail(datagram,
         "unknown command '" + std::string(command) + "' (known: load, show, run, status)");
  }
  return r;
}

std::uint32_t requestNumber(std::string_view datagram) {
  std::string_view rest = trimmed(datagram);
  std::uint32_t seq = 0;
  return number(word(rest), seq) ? seq : 0;
}

std::string formatReply(const Reply& r) {
  std::string out = std::to_string(r.seq) + (r.ok ? " ok" : " error");
  if (!r.text.empty()) out += " " + r.text;
  return out;
}

Reply parseReply(std::string_view datagram) {
  std::string_view rest = trimmed(datagram);
  Reply r;
  r.seq = sequenceNumber(datagram, rest);
  const std::string_view verdict = word(rest);
  if (verdict != "ok" && verdict != "error") fail(datagram, "a reply says 'ok' or 'error'");
  r.ok = verdict == "ok";
  r.text = std::string(trimmed(rest));
  return r;
}

}  // namespace gridscan::sim::control

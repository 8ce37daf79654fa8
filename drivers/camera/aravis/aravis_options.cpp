#include "drivers/camera/aravis/aravis_options.h"

#include <charconv>
#include <set>

#include "pipeline/core/error.h"

namespace gridscan::drivers::aravis {
namespace {

// GigE Vision packet sizes: from the IPv4 minimum datagram every host reassembles to the largest
// UDP payload Aravis's stream takes.
constexpr int kMinPacketSize = 576;
constexpr int kMaxPacketSize = 65518;
// A socket buffer below one packet could hold nothing; above 1 GiB is a typo.
constexpr int kMinSocketBuffer = 4096;
constexpr int kMaxSocketBuffer = 1 << 30;

std::optional<int> parseInt(std::string_view text) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

class OptionError {
 public:
  OptionError(std::string_view uri, std::string_view name) : prefix_(std::string(uri)) {
    prefix_ += ": option " + std::string(name) + ": ";
  }
  [[noreturn]] void fail(const std::string& what) const { throw Error(prefix_ + what); }

 private:
  std::string prefix_;
};

int sizeIn(const OptionError& error, std::string_view text, int lo, int hi) {
  const std::optional<int> value = parseInt(text);
  if (!value || *value < lo || *value > hi)
    error.fail("'" + std::string(text) + "' is not a whole number of bytes in " +
               std::to_string(lo) + " .. " + std::to_string(hi));
  return *value;
}

void apply(AravisOptions& o, std::string_view uri, std::string_view name, std::string_view value) {
  const OptionError error(uri, name);
  if (name == "packet-size") {
    o.packet_size = value == "auto" ? AravisOptions::kAutoPacketSize
                                    : sizeIn(error, value, kMinPacketSize, kMaxPacketSize);
  } else if (name == "socket-buffer") {
    constexpr std::string_view kFixed = "fixed:";
    if (value == "auto")
      o.socket_buffer_bytes.reset();
    else if (value.substr(0, kFixed.size()) == kFixed)
      o.socket_buffer_bytes =
          sizeIn(error, value.substr(kFixed.size()), kMinSocketBuffer, kMaxSocketBuffer);
    else
      error.fail("'" + std::string(value) + "' is not auto or fixed:<bytes>");
  } else if (name == "packet-resend") {
    if (value != "always" && value != "never")
      error.fail("'" + std::string(value) + "' is not always or never");
    o.packet_resend = value == "always";
  } else {
    error.fail("unknown (options are packet-size, socket-buffer, packet-resend)");
  }
}

}  // namespace

AravisOptions parseAravisOptions(std::string_view uri, std::string_view argument) {
  AravisOptions o;
  const std::size_t query = argument.find('?');
  o.device_id = std::string(argument.substr(0, query));
  if (query == std::string_view::npos) return o;
  std::set<std::string, std::less<>> seen;
  std::string_view rest = argument.substr(query + 1);
  for (;;) {
    const std::size_t amp = rest.find('&');
    const std::string_view item = rest.substr(0, amp);
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0)
      throw Error(std::string(uri) + ": option '" + std::string(item) + "' is not <name>=<value>");
    const std::string_view name = item.substr(0, eq);
    if (!seen.insert(std::string(name)).second)
      throw Error(std::string(uri) + ": option " + std::string(name) + " is given twice");
    apply(o, uri, name, item.substr(eq + 1));
    if (amp == std::string_view::npos) return o;
    rest = rest.substr(amp + 1);
  }
}

}  // namespace gridscan::drivers::aravis

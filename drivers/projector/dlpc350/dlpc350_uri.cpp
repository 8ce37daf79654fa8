#include "drivers/projector/dlpc350/dlpc350_uri.h"

#include <charconv>
#include <set>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::drivers::dlpc350 {
namespace {

// A decimal integer in low..high, the whole of `text`.
bool parseInt(std::string_view text, int low, int high, int& value) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && ec == std::errc() && end == text.data() + text.size() && value >= low &&
         value <= high;
}

void parseLocation(std::string_view text, Dlpc350Uri& uri, const std::string& id) {
  const auto bad = [&] {
    return Error(id + ": location '" + std::string(text) +
                 "' is not <bus>-<port>[.<port>...] (numbers, as in /sys/bus/usb/devices: 1-1, "
                 "3-2.4)");
  };
  const std::size_t dash = text.find('-');
  if (dash == std::string_view::npos || !parseInt(text.substr(0, dash), 1, 255, uri.bus))
    throw bad();
  std::string_view rest = text.substr(dash + 1);
  while (true) {
    const std::size_t dot = rest.find('.');
    int port = 0;
    if (!parseInt(rest.substr(0, dot), 1, 255, port) || uri.ports.size() == 7) throw bad();
    uri.ports.push_back(static_cast<std::uint8_t>(port));
    if (dot == std::string_view::npos) break;
    rest = rest.substr(dot + 1);
  }
}

Leds parseLeds(std::string_view text, const std::string& id) {
  static const std::pair<const char*, Leds> kNames[] = {
      {"red", Leds::kRed},    {"green", Leds::kGreen},     {"yellow", Leds::kYellow},
      {"blue", Leds::kBlue},  {"magenta", Leds::kMagenta}, {"cyan", Leds::kCyan},
      {"white", Leds::kWhite}};
  for (const auto& [name, leds] : kNames)
    if (text == name) return leds;
  throw Error(id + ": leds='" + std::string(text) +
              "' is not one of red, green, yellow, blue, magenta, cyan, white");
}

}  // namespace

Dlpc350Uri parseDlpc350Uri(std::string_view argument, const std::string& id) {
  Dlpc350Uri uri;
  const std::size_t query = argument.find('?');
  const std::string_view location = argument.substr(0, query);
  if (!location.empty()) parseLocation(location, uri, id);
  if (query == std::string_view::npos) return uri;
  std::set<std::string> seen;
  std::string_view rest = argument.substr(query + 1);
  while (true) {
    const std::size_t amp = rest.find('&');
    const std::string_view option = rest.substr(0, amp);
    const std::size_t eq = option.find('=');
    const std::string key(option.substr(0, eq));
    if (key != "image" && key != "leds" && key != "timeout")
      throw Error(id + ": unknown option '" + std::string(option) +
                  "' (options: image=, leds=, timeout=)");
    if (eq == std::string_view::npos)
      throw Error(id + ": option '" + key + "' needs a value (" + key + "=...)");
    if (!seen.insert(key).second) throw Error(id + ": option '" + key + "' is given twice");
    const std::string_view value = option.substr(eq + 1);
    int number = 0;
    if (key == "leds") {
      uri.leds = parseLeds(value, id);
    } else if (key == "image") {
      if (!parseInt(value, 0, 255, number))
        throw Error(id + ": image='" + std::string(value) +
                    "' is not a flash image index (0..255)");
      uri.first_image = number;
    } else {
      if (!parseInt(value, 1, 600000, number))
        throw Error(id + ": timeout='" + std::string(value) +
                    "' is not a number of milliseconds (1..600000)");
      uri.timeout = std::chrono::milliseconds(number);
    }
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return uri;
}

std::string locationText(const Dlpc350Uri& uri) {
  if (uri.ports.empty()) return "";
  std::string out = std::to_string(uri.bus) + "-";
  for (std::size_t i = 0; i < uri.ports.size(); ++i)
    out += (i ? "." : "") + std::to_string(uri.ports[i]);
  return out;
}

}  // namespace gridscan::drivers::dlpc350

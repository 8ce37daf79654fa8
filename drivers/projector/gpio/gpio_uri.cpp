#include "drivers/projector/gpio/gpio_uri.h"

#include <charconv>
#include <cstdint>
#include <set>

#include "pipeline/core/error.h"

namespace gridscan::drivers::gpio {
namespace {

LineSpec parseLine(std::string_view text, const std::string& id, const char* what) {
  LineSpec line;
  if (text.empty())
    throw Error(id + ": no " + what + " line: name one as <chip>:<offset> or by its name");
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos) {
    line.name = std::string(text);
    return line;
  }
  line.chip = std::string(text.substr(0, colon));
  const std::string_view digits = text.substr(colon + 1);
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), line.offset);
  if (line.chip.empty() || digits.empty() || ec != std::errc() ||
      end != digits.data() + digits.size())
    throw Error(id + ": " + what + " line '" + std::string(text) +
                "' is neither <chip>:<offset> (an offset is a number) nor a line name (which has "
                "no ':')");
  return line;
}

std::chrono::nanoseconds parseDuration(std::string_view text, const std::string& id,
                                       const char* option) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  const std::string_view unit(end, static_cast<std::size_t>(text.data() + text.size() - end));
  std::int64_t scale = 0;
  if (unit == "ns") scale = 1;
  if (unit == "us") scale = 1000;
  if (unit == "ms") scale = 1000 * 1000;
  if (unit == "s") scale = 1000 * 1000 * 1000;
  if (ec != std::errc() || end == text.data() || scale == 0 || value <= 0 ||
      value > INT64_MAX / scale)
    throw Error(id + ": " + option + "='" + std::string(text) +
                "' is not a positive duration (an integer with ns, us, ms or s: 100us)");
  return std::chrono::nanoseconds(value * scale);
}

}  // namespace

std::string durationText(std::chrono::nanoseconds d) {
  const std::int64_t ns = d.count();
  if (ns % 1000000000 == 0) return std::to_string(ns / 1000000000) + "s";
  if (ns % 1000000 == 0) return std::to_string(ns / 1000000) + "ms";
  if (ns % 1000 == 0) return std::to_string(ns / 1000) + "us";
  return std::to_string(ns) + "ns";
}

GpioUri parseGpioUri(std::string_view argument, const std::string& id) {
  GpioUri uri;
  const std::size_t query = argument.find('?');
  uri.output = parseLine(argument.substr(0, query), id, "trigger");
  bool input_active_low = false;
  std::set<std::string> seen;
  std::string_view rest =
      query == std::string_view::npos ? std::string_view() : argument.substr(query + 1);
  while (query != std::string_view::npos) {
    const std::size_t amp = rest.find('&');
    const std::string_view option = rest.substr(0, amp);
    const std::size_t eq = option.find('=');
    const std::string key(option.substr(0, eq));
    const std::string_view value =
        eq == std::string_view::npos ? std::string_view() : option.substr(eq + 1);
    const bool flag = key == "active-low" || key == "input-active-low";
    const bool valued = key == "width" || key == "period" || key == "input";
    if (!flag && !valued)
      throw Error(id + ": unknown option '" + std::string(option) +
                  "' (options: active-low, width=, period=, input=, input-active-low)");
    if (flag && eq != std::string_view::npos)
      throw Error(id + ": option '" + key + "' takes no value");
    if (valued && eq == std::string_view::npos) throw Error(id + ": option '" + key + "' needs =");
    if (!seen.insert(key).second) throw Error(id + ": option '" + key + "' is given twice");
    if (key == "active-low") uri.output.active_low = true;
    if (key == "input-active-low") input_active_low = true;
    if (key == "width") uri.width = parseDuration(value, id, "width");
    if (key == "period") uri.period = parseDuration(value, id, "period");
    if (key == "input") uri.input = parseLine(value, id, "input");
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  if (input_active_low) {
    if (!uri.input) throw Error(id + ": input-active-low without input=");
    uri.input->active_low = true;
  }
  if (uri.width >= uri.period)
    throw Error(id + ": width " + durationText(uri.width) + " is not shorter than period " +
                durationText(uri.period) + " (a pulse must end before the next begins)");
  return uri;
}

}  // namespace gridscan::drivers::gpio

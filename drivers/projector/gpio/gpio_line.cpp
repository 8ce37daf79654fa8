#include "drivers/projector/gpio/gpio_line.h"

#include <poll.h>

#include <cerrno>
#include <cstring>

#include "pipeline/core/error.h"

namespace gridscan::drivers::gpio {
namespace {

std::string errnoText(int e) {
  return std::strerror(e);
}

}  // namespace

GpioLine::GpioLine(const LineSpec& spec, Direction direction, const std::string& id) : id_(id) {
  if (spec.chip.empty()) {
    errno = 0;
    line_ = gpiod_line_find(spec.name.c_str());
    if (!line_)
      throw Error(id + ": no GPIO chip has a line named '" + spec.name + "'" +
                  (errno && errno != ENOENT ? " (" + errnoText(errno) + ")" : ""));
    chip_ = gpiod_line_get_chip(line_);
    name_ = spec.name + " (" + gpiod_chip_name(chip_) + ":" +
            std::to_string(gpiod_line_offset(line_)) + ")";
  } else {
    chip_ = gpiod_chip_open_lookup(spec.chip.c_str());
    if (!chip_)
      throw Error(id + ": GPIO chip '" + spec.chip + "' does not open (" + errnoText(errno) + ")");
    const unsigned lines = gpiod_chip_num_lines(chip_);
    if (spec.offset >= lines) {
      const std::string chip_name = gpiod_chip_name(chip_);
      gpiod_chip_close(chip_);
      throw Error(id + ": line " + std::to_string(spec.offset) + " is beyond chip " + chip_name +
                  ", which has " + std::to_string(lines) + " lines (0.." +
                  std::to_string(lines - 1) + ")");
    }
    line_ = gpiod_chip_get_line(chip_, spec.offset);
    name_ = std::string(gpiod_chip_name(chip_)) + ":" + std::to_string(spec.offset);
    const char* label = gpiod_chip_label(chip_);
    if (label && *label) name_ += std::string(" (") + label + ")";
  }

  const int flags = spec.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  const int rc = direction == Direction::kOutput
                     ? gpiod_line_request_output_flags(line_, kConsumer, flags, 0)
                     : gpiod_line_request_both_edges_events_flags(line_, kConsumer, flags);
  if (rc != 0) {
    const int e = errno;
    std::string why = errnoText(e);
    if (e == EBUSY && gpiod_line_update(line_) == 0 && gpiod_line_is_used(line_)) {
      const char* consumer = gpiod_line_consumer(line_);
      why = std::string("it is in use by ") +
            (consumer && *consumer ? "'" + std::string(consumer) + "'" : "an unnamed consumer");
    }
    gpiod_chip_close(chip_);
    throw Error(id + ": line " + name_ + " cannot be requested: " + why);
  }
}

GpioLine::~GpioLine() {
  gpiod_chip_close(chip_);
}

void GpioLine::set(bool active) {
  if (gpiod_line_set_value(line_, active ? 1 : 0) != 0)
    throw Error(id_ + ": setting line " + name_ + " failed (" + errnoText(errno) + ")");
}

int GpioLine::eventFd() const {
  return gpiod_line_event_get_fd(line_);
}

std::vector<Edge> GpioLine::readEdges() {
  gpiod_line_event events[16];
  const int n = gpiod_line_event_read_fd_multiple(eventFd(), events, 16);
  if (n < 0)
    throw Error(id_ + ": reading the events of line " + name_ + " failed (" + errnoText(errno) +
                ")");
  std::vector<Edge> out;
  for (int i = 0; i < n; ++i)
    out.push_back({events[i].event_type == GPIOD_LINE_EVENT_RISING_EDGE,
                   std::int64_t{events[i].ts.tv_sec} * 1000000000 + events[i].ts.tv_nsec});
  return out;
}

void GpioLine::discardPendingEdges() {
  pollfd fd{eventFd(), POLLIN, 0};
  while (poll(&fd, 1, 0) > 0 && (fd.revents & POLLIN)) readEdges();
}

}  // namespace gridscan::drivers::gpio

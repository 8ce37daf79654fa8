#include "tests/drivers/gpio/vm/gpio_sim.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "drivers/factory.h"

namespace gridscan::testing::gpio_sim {
namespace {

const char* kConfig = "/sys/kernel/config/gpio-sim/chip0";

std::string readLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("cannot read " + path);
  return line;
}

std::string linePath(unsigned offset, const char* attribute) {
  return "/sys/devices/platform/" + readLine(std::string(kConfig) + "/dev_name") + "/" +
         chipName() + "/sim_gpio" + std::to_string(offset) + "/" + attribute;
}

}  // namespace

std::string chipName() {
  return readLine(std::string(kConfig) + "/bank0/chip_name");
}

std::string uri(unsigned offset, const std::string& options) {
  return "gpio:" + chipName() + ":" + std::to_string(offset) + options;
}

std::unique_ptr<drivers::gpio::GpioProjector> openProjector(const std::string& uri) {
  std::unique_ptr<drivers::Projector> projector = drivers::makeProjector(uri);
  if (!dynamic_cast<drivers::gpio::GpioProjector*>(projector.get()))
    throw std::runtime_error(uri + " did not make a GpioProjector");
  return std::unique_ptr<drivers::gpio::GpioProjector>(
      static_cast<drivers::gpio::GpioProjector*>(projector.release()));
}

int value(unsigned offset) {
  return std::stoi(readLine(linePath(offset, "value")));
}

void pull(unsigned offset, bool up) {
  const std::string path = linePath(offset, "pull");
  std::ofstream out(path);
  out << (up ? "pull-up" : "pull-down") << std::flush;
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::int64_t nowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

Sampler::Sampler(unsigned offset, std::function<void(const Transition&)> on_change)
    : on_change_(std::move(on_change)), thread_([this, offset] { loop(offset); }) {}

Sampler::~Sampler() {
  stop_ = true;
  thread_.join();
}

std::vector<Transition> Sampler::transitions() const {
  const std::lock_guard lock(mutex_);
  return transitions_;
}

void Sampler::loop(unsigned offset) {
  // One descriptor, re-read from offset 0: sysfs answers each pread with the value now.
  const int fd = open(linePath(offset, "value").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    ADD_FAILURE() << "cannot open the sim value of line " << offset << ": " << std::strerror(errno);
    return;
  }
  char level = 0;
  std::int64_t previous_start = nowNs();
  first_ns_ = previous_start;
  while (!stop_) {
    const std::int64_t start = nowNs();
    char buffer[4] = {};
    if (pread(fd, buffer, sizeof buffer, 0) < 1) {
      ADD_FAILURE() << "reading the sim value of line " << offset << ": " << std::strerror(errno);
      break;
    }
    const std::int64_t end = nowNs();
    if (level && buffer[0] != level) {
      const Transition t{buffer[0] == '1', previous_start, end};
      {
        const std::lock_guard lock(mutex_);
        transitions_.push_back(t);
      }
      if (on_change_) on_change_(t);
    }
    level = buffer[0];
    previous_start = start;
    last_ns_ = end;
    ++samples_;
  }
  close(fd);
}

Spread spread(std::vector<double> values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) { return values[std::size_t(q * double(values.size() - 1))]; };
  return {at(0.5), at(0.99), values.back()};
}

}  // namespace gridscan::testing::gpio_sim

#include "tests/support/simcam_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "pipeline/core/error.h"
#include "sim/virtual_rig/remote_screen.h"
#include "tests/support/test_environment.h"

namespace gridscan::testing {

namespace {

// With the lock held no device of ours is on `address`, so whoever holds its GVCP port is a stray
// device (outside ctest's network namespace, or none could be made): it would answer the test.
void requireNoOtherDevice(const std::string& address) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_port = htons(3956);
  const bool parsed = inet_pton(AF_INET, address.c_str(), &at.sin_addr) == 1;
  const bool taken = fd >= 0 && parsed &&
                     bind(fd, reinterpret_cast<const sockaddr*>(&at), sizeof at) != 0 &&
                     errno == EADDRINUSE;
  if (fd >= 0) close(fd);
  if (taken)
    throw std::runtime_error("another GigE Vision device answers on " + address +
                             ":3956; stop it, or run the tests as ctest does, each in a network "
                             "namespace of its own (tests/support/run-in-own-network)");
}

}  // namespace

AddressLock::AddressLock(const std::string& address) {
  const std::string path = "/tmp/gridscan-gige-" + address + ".lock";
  // Read-only, so a lock file another user created serves as well.
  fd_ = open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0 || flock(fd_, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + path);
  try {
    requireNoOtherDevice(address);
  } catch (...) {
    close(fd_);
    throw;
  }
}

AddressLock::~AddressLock() {
  close(fd_);
}

std::vector<std::string> simcamArguments(const SimcamSetup& s) {
  std::vector<std::string> args{"--interface",    SimcamProcess::kAddress,
                                "--serial",       s.serial,
                                "--sensor",       s.sensor,
                                "--scene",        s.scene,
                                "--trigger-rate", s.trigger_rate};
  args.insert(args.end(), s.extra_args.begin(), s.extra_args.end());
  return args;
}

std::string logPath(const std::string& name) {
  std::filesystem::create_directories(tmpDir());
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  return (tmpDir() /
          (std::string(test->test_suite_name()) + "." + test->name() + "." + name + ".log"))
      .string();
}

SimcamProcess::SimcamProcess(const SimcamSetup& setup) : setup_(setup), lock_(kAddress) {
  process_ =
      std::make_unique<ChildProcess>(simcamExecutable(), simcamArguments(setup), logPath("simcam"));
  sim::RemoteScreen link(kAddress, sim::control::kDefaultPort);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  for (;;) {
    if (!process_->running())
      throw std::runtime_error("gridscan-simcam exited while starting:\n" + process_->output());
    try {
      link.status();
      return;
    } catch (const Error&) {
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("gridscan-simcam did not come up in 60 s:\n" + process_->output());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
}

}  // namespace gridscan::testing

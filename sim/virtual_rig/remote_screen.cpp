#include "sim/virtual_rig/remote_screen.h"

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "pipeline/core/error.h"
#include "sim/virtual_rig/udp_socket.h"

namespace gridscan::sim {

RemoteScreen::RemoteScreen(const std::string& address, int port)
    : where_("simcam " + address + ":" + std::to_string(port)) {
  const sockaddr_in to = ipv4SocketAddress(address, port, where_);
  fd_ = udpSocket(where_);
  // Connected, so the kernel reports "port unreachable" when no simcam listens there.
  if (connect(fd_, reinterpret_cast<const sockaddr*>(&to), sizeof to) != 0) {
    const int e = errno;
    close(fd_);
    throw Error(where_ + ": cannot reach it: " + std::strerror(e));
  }
}

RemoteScreen::~RemoteScreen() {
  close(fd_);
}

void RemoteScreen::load(const PatternSequence& sequence) {
  control::Request r;
  r.command = control::Request::Command::kLoad;
  r.sequence = sequence.text();
  request(std::move(r));
}

void RemoteScreen::show(std::optional<int> pattern, int view) {
  control::Request r;
  r.command = control::Request::Command::kShow;
  r.pattern = pattern;
  r.view = view;
  request(std::move(r));
}

void RemoteScreen::run(std::chrono::microseconds exposure, std::chrono::microseconds period,
                       int view) {
  control::Request r;
  r.command = control::Request::Command::kRun;
  r.exposure_us = exposure.count();
  r.period_us = period.count();
  r.view = view;
  request(std::move(r));
}

std::string RemoteScreen::status() {
  control::Request r;
  r.command = control::Request::Command::kStatus;
  return request(std::move(r)).text;
}

control::Reply RemoteScreen::request(control::Request r) {
  r.seq = next_seq_++;
  const std::string message = control::formatRequest(r);
  char buffer[control::kMaxDatagram];
  for (int attempt = 0; attempt < kTries; ++attempt) {
    if (send(fd_, message.data(), message.size(), 0) < 0 && errno != ECONNREFUSED)
      throw Error(where_ + ": sending '" + message + "': " + std::strerror(errno));
    pollfd p{fd_, POLLIN, 0};
    while (poll(&p, 1, kReplyTimeoutMs) > 0) {
      const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
      if (n < 0 && errno == ECONNREFUSED)
        throw Error(where_ + ": nothing listens there (is gridscan-simcam running?)");
      if (n < 0) throw Error(where_ + ": receiving: " + std::strerror(errno));
      const control::Reply reply = control::parseReply({buffer, std::size_t(n)});
      if (reply.seq != r.seq) continue;  // a late answer to an earlier request
      if (!reply.ok) throw Error(where_ + ": " + reply.text);
      return reply;
    }
  }
  throw Error(where_ + ": no answer to '" + message.substr(0, 80) + "' after " +
              std::to_string(kTries) + " tries of " + std::to_string(kReplyTimeoutMs) + " ms");
}

}  // namespace gridscan::sim

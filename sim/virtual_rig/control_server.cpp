#include "sim/virtual_rig/control_server.h"

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <utility>

#include "pipeline/core/error.h"
#include "sim/virtual_rig/control_protocol.h"
#include "sim/virtual_rig/udp_socket.h"

namespace gridscan::sim {

ControlServer::ControlServer(const std::string& address, int port, VirtualRig& rig, bool verbose,
                             std::function<void()> on_load)
    : rig_(rig), verbose_(verbose), on_load_(std::move(on_load)) {
  const std::string where = address + ":" + std::to_string(port) + " (control)";
  const sockaddr_in at = ipv4SocketAddress(address, port, where);
  fd_ = udpSocket(where);
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&at), sizeof at) != 0) {
    const int error = errno;
    close(fd_);
    throw Error(where +
                (error == EADDRINUSE
                     ? " is in use (another gridscan-simcam?); choose another --control-port"
                     : ": cannot bind: " + std::string(std::strerror(error))));
  }
}

ControlServer::~ControlServer() {
  close(fd_);
}

void ControlServer::handleOne() {
  char buffer[control::kMaxDatagram];
  sockaddr_in from{};
  socklen_t from_size = sizeof from;
  const ssize_t n =
      recvfrom(fd_, buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &from_size);
  if (n < 0) return;  // a stray ICMP error from an earlier reply; nothing to answer
  const std::string datagram(buffer, std::size_t(n));
  control::Reply reply;
  reply.seq = control::requestNumber(datagram);
  try {
    reply.text = apply(datagram);
    reply.ok = true;
  } catch (const Error& e) {
    reply.text = e.what();
    std::fprintf(stderr, "control port: %s\n", e.what());
  }
  const std::string out = control::formatReply(reply);
  sendto(fd_, out.data(), out.size(), 0, reinterpret_cast<const sockaddr*>(&from), from_size);
}

std::string ControlServer::apply(const std::string& datagram) {
  using Command = control::Request::Command;
  const control::Request request = control::parseRequest(datagram);
  switch (request.command) {
    case Command::kLoad: {
      const PatternSequence sequence = PatternSequence::parse(request.sequence);
      rig_.load(sequence);
      if (on_load_) on_load_();
      std::fprintf(stderr, "control port: loaded %s (%d patterns)\n", sequence.text().c_str(),
                   sequence.count());
      return {};
    }
    case Command::kShow:
      rig_.show(request.pattern, request.view);
      if (verbose_)
        std::fprintf(stderr, "control port: showing %s on view %d\n",
                     request.pattern ? std::to_string(*request.pattern).c_str() : "dark",
                     request.view);
      return {};
    case Command::kRun:
      rig_.run(std::chrono::microseconds(request.exposure_us),
               std::chrono::microseconds(request.period_us), request.view);
      if (verbose_)
        std::fprintf(stderr, "control port: running the sequence at %lld us on view %d\n",
                     static_cast<long long>(request.period_us), request.view);
      return {};
    case Command::kStatus: {
      const VirtualRig::Showing s = rig_.showing();
      return "pattern=" + (s.pattern ? std::to_string(*s.pattern) : std::string("dark")) +
             " view=" + std::to_string(s.view) +
             " sequence=" + (s.sequence ? s.sequence->text() : std::string("none"));
    }
  }
  return {};
}

}  // namespace gridscan::sim

#include "sim/virtual_rig/udp_socket.h"

#include <arpa/inet.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include "pipeline/core/error.h"

namespace gridscan::sim {

sockaddr_in ipv4SocketAddress(const std::string& address, int port, const std::string& where) {
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_port = htons(std::uint16_t(port));
  if (port < 1 || port > 65535 || inet_pton(AF_INET, address.c_str(), &at.sin_addr) != 1)
    throw Error(where + ": not an IPv4 address and port");
  return at;
}

int udpSocket(const std::string& where) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw Error(where + ": cannot create a UDP socket: " + std::strerror(errno));
  return fd;
}

}  // namespace gridscan::sim

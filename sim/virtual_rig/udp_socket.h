// IPv4 UDP sockets, as the virtual rig's control port and its clients open them.
#pragma once

#include <netinet/in.h>

#include <string>

namespace gridscan::sim {

// The socket address of `address`:`port`; gridscan::Error "<where>: not an IPv4 address and port"
// for anything but an IPv4 address and a port in 1..65535.
sockaddr_in ipv4SocketAddress(const std::string& address, int port, const std::string& where);

// A new UDP socket, closed on exec; the caller closes it. gridscan::Error "<where>: cannot create a
// UDP socket: ..." when the system refuses one.
int udpSocket(const std::string& where);

}  // namespace gridscan::sim

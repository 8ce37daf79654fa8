// --interface takes an IPv4 address or an interface name, as arv-fake-gv-camera does; the sockets
// need the address.
#pragma once

#include <string>

namespace gridscan::simcam {

// `name_or_address` itself when it is an IPv4 address, else the IPv4 address of the local
// interface of that name. Throws gridscan::Error when there is no such interface.
std::string interfaceAddress(const std::string& name_or_address);

}  // namespace gridscan::simcam

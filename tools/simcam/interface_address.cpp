#include "tools/simcam/interface_address.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <memory>

#include "pipeline/core/error.h"

namespace gridscan::simcam {

std::string interfaceAddress(const std::string& name_or_address) {
  in_addr parsed{};
  if (inet_pton(AF_INET, name_or_address.c_str(), &parsed) == 1) return name_or_address;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) throw Error("cannot list the network interfaces");
  const std::unique_ptr<ifaddrs, void (*)(ifaddrs*)> owner(list, freeifaddrs);
  for (const ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET || name_or_address != i->ifa_name)
      continue;
    char text[INET_ADDRSTRLEN];
    const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    return inet_ntop(AF_INET, &in->sin_addr, text, sizeof text);
  }
  throw Error("interface '" + name_or_address + "' is neither an IPv4 address nor a local " +
              "interface with one");
}

}  // namespace gridscan::simcam

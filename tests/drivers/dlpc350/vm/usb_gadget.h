// The VM's DLPC350 stand-in: a configfs HID gadget 0451:6401 on dummy_hcd (guest.sh loads the
// modules and mounts configfs), whose firmware side fake-dlpc350 plays.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tests/support/child_process.h"

namespace gridscan::testing::usb_gadget {

// The gadget's UDC file: "" unbinds it (an unplug), dummy_udc.0 binds it.
inline constexpr const char* kUdcFile = "/sys/kernel/config/usb_gadget/dlpc350/UDC";
// Where the host sees it: the one port of dummy_hcd's root hub.
inline constexpr const char* kLocation = "1-1";

// Makes the gadget once, then (each call) binds it and waits until the host has configured it
// and usbhid has bound its interface.
void plugIn();
// Unbinds it and waits until the host has seen it go.
void unplug();
// Waits until the host has seen it go (after fake-dlpc350 --unplug-at unbound it).
void waitUnplugged();
// Whether the kernel's hid driver holds the interface now.
bool usbhidBound();

// fake-dlpc350 with `args`, once it has /dev/hidg0 open.
std::unique_ptr<ChildProcess> startFirmware(const std::vector<std::string>& args = {});
// The messages it received, one line of hex each ("ready" and "unplugged" left out).
std::vector<std::string> received(const ChildProcess& firmware);

}  // namespace gridscan::testing::usb_gadget

// The DLPC350's USB side: the HID interface of device 0451:6401 through libusb, taken from the
// kernel's hid driver if it holds it, and its interrupt endpoints, each transfer bounded by a
// timeout. Reports only; what they say is dlpc350_framing.h's.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivers/projector/dlpc350/dlpc350_framing.h"

struct libusb_context;
struct libusb_device_handle;

namespace gridscan::drivers::dlpc350 {

constexpr std::uint16_t kVendorId = 0x0451;
constexpr std::uint16_t kProductId = 0x6401;

class UsbHid {
 public:
  // `ports` empty: the first 0451:6401 device; otherwise the one at that bus and port path.
  // Throws gridscan::Error starting with `id` when there is none, or it cannot be opened or
  // claimed.
  UsbHid(int bus, const std::vector<std::uint8_t>& ports, std::chrono::milliseconds timeout,
         const std::string& id);
  ~UsbHid();
  UsbHid(const UsbHid&) = delete;
  UsbHid& operator=(const UsbHid&) = delete;

  // Throw gridscan::Error starting with the id and naming `what` (the command) for a timeout, a
  // device that went away, or another transfer failure. read() skips zero-length packets.
  void write(const Report& report, const std::string& what);
  Report read(const std::string& what);

  // Where it is: "1-1".
  const std::string& location() const { return location_; }

 private:
  [[noreturn]] void fail(int status, const char* direction, const std::string& what);

  struct CloseContext {
    void operator()(libusb_context* context) const;
  };
  struct CloseHandle {
    void operator()(libusb_device_handle* handle) const;
  };

  std::string id_;
  std::chrono::milliseconds timeout_;
  // In this order, so that the handle closes before its context ends.
  std::unique_ptr<libusb_context, CloseContext> context_;
  std::unique_ptr<libusb_device_handle, CloseHandle> handle_;
  int interface_ = -1;  // claimed, once >= 0
  std::uint8_t in_endpoint_ = 0;
  std::uint8_t out_endpoint_ = 0;
  std::string location_;
};

}  // namespace gridscan::drivers::dlpc350

#include "drivers/projector/dlpc350/dlpc350_usb.h"

#include <libusb-1.0/libusb.h>

#include <algorithm>

#include "pipeline/core/error.h"

namespace gridscan::drivers::dlpc350 {
namespace {

std::string usbError(int status) {
  return std::string(libusb_error_name(status)) + ": " + libusb_strerror(status);
}

std::string locationOf(libusb_device* device) {
  std::uint8_t ports[8];
  const int n = libusb_get_port_numbers(device, ports, sizeof ports);
  std::string out = std::to_string(libusb_get_bus_number(device)) + "-";
  for (int i = 0; i < n; ++i) out += (i ? "." : "") + std::to_string(ports[i]);
  return out;
}

struct DeviceList {
  libusb_device** devices = nullptr;
  ssize_t count = 0;
  ~DeviceList() {
    if (devices) libusb_free_device_list(devices, 1);
  }
};

}  // namespace

UsbHid::UsbHid(int bus, const std::vector<std::uint8_t>& ports, std::chrono::milliseconds timeout,
               const std::string& id)
    : id_(id), timeout_(timeout) {
  libusb_context* context = nullptr;
  if (const int status = libusb_init(&context); status < 0)
    throw Error(id_ + ": libusb could not start (" + usbError(status) + ")");
  context_.reset(context);
  DeviceList list;
  list.count = libusb_get_device_list(context, &list.devices);
  if (list.count < 0)
    throw Error(id_ + ": cannot list the USB devices (" + usbError(int(list.count)) + ")");
  libusb_device* found = nullptr;
  std::vector<std::string> others;
  for (ssize_t i = 0; i < list.count; ++i) {
    libusb_device_descriptor descriptor{};
    if (libusb_get_device_descriptor(list.devices[i], &descriptor) < 0) continue;
    if (descriptor.idVendor != kVendorId || descriptor.idProduct != kProductId) continue;
    std::uint8_t path[8];
    const int n = libusb_get_port_numbers(list.devices[i], path, sizeof path);
    const bool here = ports.empty() || (libusb_get_bus_number(list.devices[i]) == bus &&
                                        std::equal(ports.begin(), ports.end(), path, path + n));
    if (here && !found) {
      found = list.devices[i];
    } else {
      others.push_back(locationOf(list.devices[i]));
    }
  }
  if (!found) {
    std::string wanted = "no DLPC350 (USB 0451:6401) is attached";
    if (!ports.empty()) {
      wanted = "no DLPC350 (USB 0451:6401) is attached at " + std::to_string(bus) + "-";
      for (std::size_t i = 0; i < ports.size(); ++i)
        wanted += (i ? "." : "") + std::to_string(ports[i]);
    }
    std::string there;
    for (const std::string& other : others) there += (there.empty() ? "" : ", ") + other;
    throw Error(id_ + ": " + wanted + (there.empty() ? "" : " (there is one at " + there + ")"));
  }
  location_ = locationOf(found);
  libusb_device_handle* handle = nullptr;
  if (const int status = libusb_open(found, &handle); status < 0) {
    throw Error(
        id_ + ": cannot open the DLPC350 at " + location_ + " (" + usbError(status) +
        (status == LIBUSB_ERROR_ACCESS ? "; a udev rule must give this user the device" : "") +
        ")");
  }
  handle_.reset(handle);

  // The HID interface and its interrupt endpoints, from the active configuration.
  libusb_config_descriptor* config = nullptr;
  if (const int status = libusb_get_active_config_descriptor(found, &config); status < 0)
    throw Error(id_ + ": cannot read the configuration of the DLPC350 at " + location_ + " (" +
                usbError(status) + ")");
  bool have_interface = false;
  int interface = 0;
  for (int i = 0; i < config->bNumInterfaces && !have_interface; ++i) {
    for (int a = 0; a < config->interface[i].num_altsetting && !have_interface; ++a) {
      const libusb_interface_descriptor& alt = config->interface[i].altsetting[a];
      if (alt.bInterfaceClass != LIBUSB_CLASS_HID) continue;
      std::uint8_t in = 0;
      std::uint8_t out = 0;
      for (int e = 0; e < alt.bNumEndpoints; ++e) {
        const libusb_endpoint_descriptor& ep = alt.endpoint[e];
        if ((ep.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) != LIBUSB_TRANSFER_TYPE_INTERRUPT)
          continue;
        if (ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) {
          in = ep.bEndpointAddress;
        } else {
          out = ep.bEndpointAddress;
        }
      }
      if (in && out) {
        interface = alt.bInterfaceNumber;
        in_endpoint_ = in;
        out_endpoint_ = out;
        have_interface = true;
      }
    }
  }
  libusb_free_config_descriptor(config);
  if (!have_interface)
    throw Error(id_ + ": the device at " + location_ +
                " has no HID interface with interrupt IN and OUT endpoints; it is not a DLPC350");

  // The kernel's usbhid binds the device as it appears; libusb gives it back on release.
  libusb_set_auto_detach_kernel_driver(handle, 1);
  if (const int status = libusb_claim_interface(handle, interface); status < 0)
    throw Error(id_ + ": cannot claim the DLPC350's interface at " + location_ + " (" +
                usbError(status) +
                (status == LIBUSB_ERROR_BUSY ? "; another program holds it" : "") + ")");
  interface_ = interface;
}

UsbHid::~UsbHid() {
  if (interface_ >= 0) libusb_release_interface(handle_.get(), interface_);
}

void UsbHid::CloseContext::operator()(libusb_context* context) const {
  libusb_exit(context);
}

void UsbHid::CloseHandle::operator()(libusb_device_handle* handle) const {
  libusb_close(handle);
}

void UsbHid::fail(int status, const char* direction, const std::string& what) {
  std::string cause;
  if (status == LIBUSB_ERROR_TIMEOUT) {
    cause = "the device did not " + std::string(direction) + " within " +
            std::to_string(timeout_.count()) + " ms";
  } else if (status == LIBUSB_ERROR_NO_DEVICE) {
    cause = "the device is gone (unplugged?) (" + usbError(status) + ")";
  } else {
    cause = "the transfer failed (" + usbError(status) + ")";
  }
  throw Error(id_ + ": " + what + ": " + cause);
}

void UsbHid::write(const Report& report, const std::string& what) {
  Report copy = report;  // libusb takes a mutable buffer
  int sent = 0;
  const int status =
      libusb_interrupt_transfer(handle_.get(), out_endpoint_, copy.data(), int(copy.size()), &sent,
                                static_cast<unsigned>(timeout_.count()));
  if (status < 0) fail(status, "take the command", what);
  if (sent != int(copy.size()))
    throw Error(id_ + ": " + what + ": the device took " + std::to_string(sent) + " of " +
                std::to_string(copy.size()) + " bytes");
}

Report UsbHid::read(const std::string& what) {
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    // The remaining time, at least 1 ms: libusb takes 0 as no timeout at all.
    const unsigned wait = static_cast<unsigned>(std::max<long long>(left.count(), 1));
    Report report{};
    int got = 0;
    const int status = libusb_interrupt_transfer(handle_.get(), in_endpoint_, report.data(),
                                                 int(report.size()), &got, wait);
    if (status < 0) fail(status, "answer", what);
    if (got == 0) {
      if (left.count() <= 0) fail(LIBUSB_ERROR_TIMEOUT, "answer", what);
      continue;  // a zero-length packet ends a full-size report
    }
    if (got != int(kReportSize))
      throw Error(id_ + ": " + what + ": the device answered " + std::to_string(got) +
                  " bytes, not a " + std::to_string(kReportSize) + "-byte report");
    return report;
  }
}

}  // namespace gridscan::drivers::dlpc350

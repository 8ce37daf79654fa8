#include "tests/drivers/dlpc350/vm/usb_gadget.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/support/test_environment.h"

namespace gridscan::testing::usb_gadget {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const fs::path kGadget = "/sys/kernel/config/usb_gadget/dlpc350";
const fs::path kDevice = fs::path("/sys/bus/usb/devices") / kLocation;

void put(const fs::path& path, const std::string& value) {
  std::ofstream out(path, std::ios::binary);
  out << value;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string get(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Waits up to 20 s (the guest's clock) for `done`.
template <typename F>
void waitFor(F done, const std::string& what) {
  for (int i = 0; i < 2000; ++i) {
    if (done()) return;
    std::this_thread::sleep_for(10ms);
  }
  throw std::runtime_error("timed out waiting for " + what);
}

// A vendor-page report descriptor: 64-byte input and output reports, no report IDs.
const unsigned char kReportDescriptor[] = {
    0x06, 0x00, 0xFF,                    // usage page (vendor 0xFF00)
    0x09, 0x01,                          // usage 1
    0xA1, 0x01,                          // collection (application)
    0x15, 0x00,                          //   logical minimum 0
    0x26, 0xFF, 0x00,                    //   logical maximum 255
    0x75, 0x08,                          //   report size 8
    0x95, 0x40,                          //   report count 64
    0x09, 0x01, 0x81, 0x02,              // input (data, variable, absolute)
    0x95, 0x40, 0x09, 0x01, 0x91, 0x02,  // output (data, variable, absolute)
    0xC0,                                // end collection
};

void make() {
  if (fs::exists(kGadget)) return;
  fs::create_directory(kGadget);
  put(kGadget / "idVendor", "0x0451");
  put(kGadget / "idProduct", "0x6401");
  fs::create_directories(kGadget / "strings/0x409");
  put(kGadget / "strings/0x409/product", "DLPC350");
  put(kGadget / "strings/0x409/manufacturer", "Texas Instruments (emulated)");
  put(kGadget / "strings/0x409/serialnumber", "gridscan-vm");
  fs::create_directories(kGadget / "configs/c.1");
  const fs::path hid = kGadget / "functions/hid.usb0";
  fs::create_directories(hid);
  put(hid / "protocol", "0");
  put(hid / "subclass", "0");
  put(hid / "report_length", "64");
  put(hid / "report_desc",
      std::string(reinterpret_cast<const char*>(kReportDescriptor), sizeof kReportDescriptor));
  fs::create_symlink(hid, kGadget / "configs/c.1/hid.usb0");
}

}  // namespace

void plugIn() {
  make();
  put(kUdcFile, "dummy_udc.0");
  // Debian's libusb, with no udevd, sees only what is configured when it starts.
  waitFor([] { return get(kDevice / "bConfigurationValue").starts_with("1"); },
          std::string(kLocation) + " to be configured");
  waitFor([] { return usbhidBound(); }, "usbhid to bind the gadget");
}

void unplug() {
  put(kUdcFile, "\n");
  waitUnplugged();
}

void waitUnplugged() {
  waitFor([] { return !fs::exists(kDevice); }, std::string(kLocation) + " to go");
}

bool usbhidBound() {
  std::error_code error;
  const fs::path driver = fs::read_symlink(kDevice.string() + ":1.0/driver", error);
  return !error && driver.filename() == "usbhid";
}

std::unique_ptr<ChildProcess> startFirmware(const std::vector<std::string>& args) {
  fs::create_directories(tmpDir());
  static int run = 0;
  const std::string log = (tmpDir() / ("fake-dlpc350-" + std::to_string(run++) + ".log")).string();
  auto firmware = std::make_unique<ChildProcess>(GRIDSCAN_FAKE_DLPC350, args, log);
  waitFor([&] { return firmware->output().starts_with("ready\n") || !firmware->running(); },
          "fake-dlpc350 to open /dev/hidg0");
  if (!firmware->running())
    throw std::runtime_error("fake-dlpc350 did not start: " + firmware->output());
  return firmware;
}

std::vector<std::string> received(const ChildProcess& firmware) {
  std::vector<std::string> lines;
  std::istringstream in(firmware.output());
  for (std::string line; std::getline(in, line);)
    if (line != "ready" && line != "unplugged") lines.push_back(line);
  return lines;
}

}  // namespace gridscan::testing::usb_gadget

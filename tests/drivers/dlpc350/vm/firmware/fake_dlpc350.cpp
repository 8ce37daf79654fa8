// fake-dlpc350: the DLPC350's firmware side of a configfs HID gadget, for the backend's VM tests.
// It reads the host's reports from /dev/hidg0, puts each message together (a header's length
// says how many headerless reports follow), prints it on stdout as one line of hex (header and
// text, as sent), and answers as the DLPC350 does: the same flags and sequence byte, with the
// error bit for a NACK, and a read's data.
//
//   fake-dlpc350 [--images N] [--nack CODE] [--silent-from I] [--unplug-at I --udc FILE]
//                [--validate-status HEX]
//
// --images: what NUM_IMAGE_IN_FLASH (0x1A42) reads (default 4). --nack CODE (hex, 1a29): answer
// that command with the error bit. --silent-from I: answer no message from the I-th (0-based) on.
// --unplug-at I: on the I-th message, write "" to FILE (the gadget's UDC) instead of answering,
// and exit. --validate-status: the LUT_VALID (0x1A1A) read's status once it is done; the first
// read of each validation answers busy (0x80). Prints "ready" once /dev/hidg0 is open.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

constexpr std::size_t kReport = 64;

[[noreturn]] void die(const std::string& message) {
  std::fprintf(stderr, "fake-dlpc350: %s\n", message.c_str());
  std::exit(2);
}

// One report from the host; zero-length reads are skipped.
std::vector<std::uint8_t> readReport(int fd) {
  std::vector<std::uint8_t> buffer(2 * kReport);
  while (true) {
    const ssize_t n = read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) die(std::string("reading /dev/hidg0: ") + std::strerror(errno));
    if (n == 0) continue;
    buffer.resize(static_cast<std::size_t>(n));
    return buffer;
  }
}

void printLine(const std::vector<std::uint8_t>& bytes) {
  std::string line;
  for (const std::uint8_t b : bytes) {
    char hex[4];
    std::snprintf(hex, sizeof hex, "%02x", b);
    line += (line.empty() ? "" : " ") + std::string(hex);
  }
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int images = 4;
  long nack = -1;
  long silent_from = -1;
  long unplug_at = -1;
  std::string udc;
  int validate_status = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const char* value = argv[i + 1];
    if (flag == "--images") {
      images = std::atoi(value);
    } else if (flag == "--nack") {
      nack = std::strtol(value, nullptr, 16);
    } else if (flag == "--silent-from") {
      silent_from = std::atol(value);
    } else if (flag == "--unplug-at") {
      unplug_at = std::atol(value);
    } else if (flag == "--udc") {
      udc = value;
    } else if (flag == "--validate-status") {
      validate_status = static_cast<int>(std::strtol(value, nullptr, 16));
    } else {
      die("unknown argument " + flag);
    }
  }
  if (argc % 2 == 0) die("every argument takes a value");
  const int fd = open("/dev/hidg0", O_RDWR);
  if (fd < 0) die(std::string("cannot open /dev/hidg0: ") + std::strerror(errno));
  std::printf("ready\n");
  std::fflush(stdout);

  bool validating = false;
  for (long index = 0;; ++index) {
    std::vector<std::uint8_t> message = readReport(fd);
    if (message.size() < 6) die("a report of " + std::to_string(message.size()) + " bytes");
    const std::size_t length = message[2] | std::size_t{message[3]} << 8;
    // The header and the text: the first report's 60 bytes, then whole reports.
    message.resize(std::min(message.size(), std::size_t{4} + length));
    while (message.size() < 4 + length) {
      const std::vector<std::uint8_t> more = readReport(fd);
      const std::size_t take = std::min(more.size(), 4 + length - message.size());
      message.insert(message.end(), more.begin(), more.begin() + static_cast<long>(take));
    }
    printLine(message);
    if (index == unplug_at) {
      const int u = open(udc.c_str(), O_WRONLY);
      if (u < 0 || write(u, "\n", 1) != 1) die("cannot unbind through " + udc);
      close(u);
      std::printf("unplugged\n");
      std::fflush(stdout);
      return 0;
    }
    if (silent_from >= 0 && index >= silent_from) continue;
    const std::uint8_t flags = message[0];
    if ((flags & 0x40) == 0) continue;  // no reply asked for
    const int code = message[5] << 8 | message[4];
    std::vector<std::uint8_t> data;
    if (flags & 0x80) {
      if (code == 0x1A42) {
        data = {static_cast<std::uint8_t>(images)};
      } else if (code == 0x1A1A) {
        data = {static_cast<std::uint8_t>(validating ? validate_status : 0x80)};
        validating = !validating;
      } else {
        data = {0};
      }
    }
    std::vector<std::uint8_t> reply(kReport, 0);
    reply[0] = static_cast<std::uint8_t>(flags | (code == nack ? 0x20 : 0));
    reply[1] = message[1];
    reply[2] = static_cast<std::uint8_t>(data.size());
    std::copy(data.begin(), data.end(), reply.begin() + 4);
    if (write(fd, reply.data(), reply.size()) != static_cast<ssize_t>(reply.size()))
      die(std::string("writing /dev/hidg0: ") + std::strerror(errno));
  }
}

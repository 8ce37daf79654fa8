#include "pipeline/io/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include "pipeline/core/error.h"

namespace gridscan {
namespace {

[[noreturn]] void failErrno(const std::string& name, const char* action, int error) {
  throw Error(name + ": cannot " + action + ": " + std::strerror(error));
}

}  // namespace

InputFile::InputFile(const std::filesystem::path& path) : name_(path.string()) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) failErrno(name_, "open", errno);
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int error = errno;
    ::close(fd_);
    failErrno(name_, "stat", error);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw Error(name_ + ": " + (S_ISDIR(st.st_mode) ? "is a directory" : "is not a regular file") +
                ", expected a file");
  }
  size_ = std::uint64_t(st.st_size);
}

InputFile::~InputFile() {
  ::close(fd_);
}

void InputFile::read(void* out, std::size_t size) {
  auto* p = static_cast<std::uint8_t*>(out);
  while (size > 0) {
    const ssize_t got = ::read(fd_, p, size);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) failErrno(name_, "read", errno);
    if (got == 0) throw Error(name_ + ": the file ended early (was it changed while being read?)");
    p += got;
    size -= std::size_t(got);
  }
}

void writeFileAtomically(const std::filesystem::path& path,
                         std::span<const std::span<const std::uint8_t>> parts) {
  const std::string name = path.string();
  // A hidden name beside the target, unique per process and call, so rename() stays within one
  // file system and concurrent writers never share a temporary file.
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  int fd = -1;
  std::filesystem::path temp;
  for (int attempt = 0; fd < 0; ++attempt) {
    // Appended piecewise: "." + std::string trips GCC 12's -Wrestrict false positive at -O3.
    std::string hidden(".");
    hidden += path.filename().string();
    hidden += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    temp = dir / hidden;
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && (errno != EEXIST || attempt == 100))
      failErrno(name, "create a file beside", errno);
  }
  auto fail = [&](const char* action, int error) {
    ::close(fd);
    ::unlink(temp.c_str());
    failErrno(name, action, error);
  };
  for (const std::span<const std::uint8_t> part : parts) {
    const std::uint8_t* p = part.data();
    std::size_t left = part.size();
    while (left > 0) {
      const ssize_t put = ::write(fd, p, left);
      if (put < 0 && errno == EINTR) continue;
      if (put < 0) fail("write", errno);
      p += put;
      left -= std::size_t(put);
    }
  }
  if (::fsync(fd) != 0) fail("sync", errno);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    failErrno(name, "write", error);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    failErrno(name, "replace", error);
  }
  // Make the rename itself durable. The new file is already complete and in place, so a directory
  // that cannot be synced (some file systems refuse) is not an error.
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

}  // namespace gridscan

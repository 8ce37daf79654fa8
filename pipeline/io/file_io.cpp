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

namespace fs = std::filesystem;

[[noreturn]] void failErrno(const std::string& name, const char* action, int error) {
  throw Error(name + ": cannot " + action + ": " + std::strerror(error));
}

fs::path directoryOf(const fs::path& path) {
  return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

// Makes a new entry beside `path` under the first free temporary name: `create(name)` returns 0
// or an errno value, and EEXIST moves on to the next name.
template <typename Create>
fs::path createBeside(const fs::path& path, const char* action, Create create) {
  static std::atomic<unsigned> counter{0};
  const fs::path dir = directoryOf(path);
  for (int attempt = 0;; ++attempt) {
    // Appended piecewise: "." + std::string trips GCC 12's -Wrestrict false positive at -O3.
    std::string hidden(".");
    hidden += path.filename().string();
    hidden += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    fs::path temp = dir / hidden;
    const int error = create(temp);
    if (error == 0) return temp;
    if (error != EEXIST || attempt == 100) failErrno(path.string(), action, error);
  }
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

std::string readFile(const std::filesystem::path& path) {
  InputFile file(path);
  std::string bytes(file.size(), '\0');
  file.read(bytes.data(), bytes.size());
  return bytes;
}

std::string readFile(const std::filesystem::path& path, std::uint64_t max_bytes,
                     std::string_view kind) {
  InputFile file(path);
  if (file.size() > max_bytes)
    throw Error(file.name() + ": " + std::to_string(file.size()) + " bytes, more than the " +
                std::to_string(max_bytes) + " " + std::string(kind) + " may have");
  std::string bytes(file.size(), '\0');
  file.read(bytes.data(), bytes.size());
  return bytes;
}

StagedStream::StagedStream(std::filesystem::path path) : path_(std::move(path)) {
  temp_ = createBeside(path_, "create a temporary file beside it", [this](const fs::path& temp) {
    fd_ = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    return fd_ < 0 ? errno : 0;
  });
}

StagedStream::~StagedStream() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(temp_.c_str());
}

void StagedStream::fail(const char* action, int error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  failErrno(path_.string(), action, error);
}

// Big enough that a write() call costs little against the bytes it moves.
constexpr std::size_t kStreamBuffer = std::size_t(1) << 20;

void StagedStream::write(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) throw Error(path_.string() + ": written after it was finished");
  if (buffer_.size() + bytes.size() < kStreamBuffer) {
    buffer_.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    return;
  }
  // A large piece goes straight to the file, not through the buffer.
  drain();
  put(bytes.data(), bytes.size());
}

void StagedStream::drain() {
  put(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void StagedStream::put(const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (size > 0) {
    const ssize_t put = ::write(fd_, p, size);
    if (put < 0 && errno == EINTR) continue;
    if (put < 0) fail("write", errno);
    p += put;
    size -= std::size_t(put);
  }
}

void StagedStream::finish() {
  if (fd_ < 0) return;
  drain();
  if (::fsync(fd_) != 0) fail("sync", errno);
  const int closed = ::close(fd_);
  fd_ = -1;
  if (closed != 0) failErrno(path_.string(), "write", errno);
}

void StagedStream::commit() {
  finish();
  if (::rename(temp_.c_str(), path_.c_str()) != 0) failErrno(path_.string(), "replace", errno);
  committed_ = true;
  syncDirectory(directoryOf(path_));
}

StagedFile::StagedFile(std::filesystem::path path,
                       std::span<const std::span<const std::uint8_t>> parts)
    : stream_(std::move(path)) {
  for (const std::span<const std::uint8_t> part : parts) stream_.write(part);
  stream_.finish();
}

StagedFile::StagedFile(std::filesystem::path path, std::span<const std::uint8_t> bytes)
    : StagedFile(std::move(path), {&bytes, 1}) {}

StagedFile::StagedFile(std::filesystem::path path, std::string_view text)
    : StagedFile(std::move(path), asBytes(text)) {}

void writeFileAtomically(const std::filesystem::path& path,
                         std::span<const std::span<const std::uint8_t>> parts) {
  StagedFile(path, parts).commit();
}

void writeFileAtomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  StagedFile(path, bytes).commit();
}

void writeFileAtomically(const std::filesystem::path& path, std::string_view text) {
  StagedFile(path, text).commit();
}

std::filesystem::path makeStagingDirectory(const std::filesystem::path& path) {
  return createBeside(path, "create a temporary directory beside it", [](const fs::path& temp) {
    return ::mkdir(temp.c_str(), 0777) == 0 ? 0 : errno;
  });
}

void syncDirectory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace gridscan

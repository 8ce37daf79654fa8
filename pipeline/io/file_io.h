// File access for the formats: reading a regular file with its size known up front, and writing
// files atomically (a temporary name beside the destination, renamed over it). Errors are
// gridscan::Error naming the path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace gridscan {

// An open regular file (a directory, device or FIFO is refused on open).
class InputFile {
 public:
  explicit InputFile(const std::filesystem::path& path);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  // The size when opened.
  std::uint64_t size() const { return size_; }
  // Reads exactly `size` bytes at the current position; throws if the file ends first.
  void read(void* out, std::size_t size);
  const std::string& name() const { return name_; }

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::string name_;
};

// The bytes of `text`, for the byte interfaces below and elsewhere (PNG decoding).
inline std::span<const std::uint8_t> asBytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

// The whole regular file.
std::string readFile(const std::filesystem::path& path);
// The same, but a file larger than `max_bytes` is refused before anything is read, with
// "<path>: N bytes, more than the <max_bytes> <kind> may have" (kind e.g. "a calibration file").
std::string readFile(const std::filesystem::path& path, std::uint64_t max_bytes,
                     std::string_view kind);

// A file written piece by piece under a hidden temporary name beside `path` (.<name>.tmp-<pid>-<n>,
// unique per process and call, in the same directory so that the rename stays on one file
// system), for output too large to hold whole in memory (a merged mesh). write() buffers;
// finish() writes the rest and fsyncs; commit() finishes if need be, renames over `path` and
// fsyncs the directory: a reader sees the old file or the whole new one, never part of one.
// Destroyed uncommitted (an exception, a failed commit), it removes the temporary file and `path`
// stays as it was.
class StagedStream {
 public:
  explicit StagedStream(std::filesystem::path path);
  ~StagedStream();
  StagedStream(const StagedStream&) = delete;
  StagedStream& operator=(const StagedStream&) = delete;
  void write(std::span<const std::uint8_t> bytes);
  void write(std::string_view text) { write(asBytes(text)); }
  void finish();
  void commit();

 private:
  void drain();
  void put(const void* data, std::size_t size);
  [[noreturn]] void fail(const char* action, int error);

  std::filesystem::path path_;
  std::filesystem::path temp_;
  int fd_ = -1;
  std::string buffer_;
  bool committed_ = false;
};

// A file written in full by the constructor (the concatenation of `parts`, fsynced) under a
// StagedStream's temporary name, renamed over `path` by commit(); so files that must change
// together are all staged before the first commit.
class StagedFile {
 public:
  StagedFile(std::filesystem::path path, std::span<const std::span<const std::uint8_t>> parts);
  StagedFile(std::filesystem::path path, std::span<const std::uint8_t> bytes);
  StagedFile(std::filesystem::path path, std::string_view text);
  void commit() { stream_.commit(); }

 private:
  StagedStream stream_;
};

// StagedFile(path, ...).commit(): the one-call atomic write, of parts, bytes or text.
void writeFileAtomically(const std::filesystem::path& path,
                         std::span<const std::span<const std::uint8_t>> parts);
void writeFileAtomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void writeFileAtomically(const std::filesystem::path& path, std::string_view text);

// A new empty directory under a hidden temporary name beside `path`, named as StagedFile names
// its files, for staging a tree that is then renamed into place. The caller removes it.
std::filesystem::path makeStagingDirectory(const std::filesystem::path& path);

// Makes the entries created or renamed in `dir` durable. A directory that cannot be synced (some
// file systems refuse) is not an error: the entries themselves are complete.
void syncDirectory(const std::filesystem::path& dir);

}  // namespace gridscan

// File access for the formats: reading a regular file with its size known up front, and writing a
// file atomically. Errors are gridscan::Error naming the path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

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

// Writes the concatenation of `parts` to `path` through a temporary file in the same directory that
// is fsync'ed and renamed over `path`: a reader sees the old file or the whole new one, never part
// of one. On failure the temporary file is removed and `path` is untouched.
void writeFileAtomically(const std::filesystem::path& path,
                         std::span<const std::span<const std::uint8_t>> parts);

}  // namespace gridscan

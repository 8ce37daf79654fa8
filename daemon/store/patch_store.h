// PatchStore: the daemon's patches, spooled to a state directory as .gsp files, one a patch, named
// by id (<id, 12 digits>.gsp). A file is written atomically (a temporary name, fsync, rename, fsync
// of the directory), so a crash or SIGTERM at any moment leaves each patch whole or absent, and a
// restart lists every patch that was stored. The store is bounded in bytes and in count: adding a
// patch first removes the oldest (lowest id) until the new one fits both bounds.
//
// Thread-safe: the acquisition adds while the protocol server lists, reads and deletes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/io/gsp_format.h"

namespace gridscan::daemon {

struct StoreLimits {
  std::uint64_t max_bytes = 1 << 30;
  std::uint64_t max_patches = 1000;
};

// What the store knows of a patch without reading its payloads.
struct StoredPatch {
  std::uint64_t id = 0;
  PatchMetadata metadata;
  int width = 0;
  int height = 0;
  std::uint64_t valid_count = 0;
  std::vector<std::string> channels;  // "depth", "confidence", "texture", as stored
  std::uint64_t bytes = 0;            // the file's size
};

// The result of add(): the stored patch and the ids retention removed to make room.
struct AddResult {
  StoredPatch patch;
  EncodedPatch encoded;  // what was written, for the stream
  std::vector<std::uint64_t> removed;
};

class PatchStore {
 public:
  // Creates `directory` if missing, removes temporary files a killed writer left, and lists every
  // .gsp file by its header (checked: preamble, header checksum, sizes). A file that is not a
  // valid patch, or whose id differs from its name, is left where it is, untouched, and named in
  // problems(). Throws gridscan::Error naming the directory when it cannot be made or read.
  PatchStore(std::filesystem::path directory, StoreLimits limits);

  // Gives the patch the next id (one past the highest ever listed), writes it, then removes the
  // oldest patches until the store is within both bounds again. Throws gridscan::Error when the
  // patch alone is larger than max_bytes or the write fails; the store is then as it was.
  AddResult add(DepthPatch patch, const GspOptions& options = {});

  std::vector<StoredPatch> list() const;  // ascending id
  std::optional<StoredPatch> find(std::uint64_t id) const;
  // The file of a stored patch, decoded (every checksum checked); std::nullopt for an unknown id.
  std::optional<DepthPatch> read(std::uint64_t id) const;
  // Its header and payloads as stored, for the wire; std::nullopt for an unknown id.
  std::optional<EncodedPatch> readEncoded(std::uint64_t id) const;
  // False for an unknown id.
  bool remove(std::uint64_t id);

  std::uint64_t bytes() const;
  std::size_t count() const;
  const StoreLimits& limits() const { return limits_; }
  const std::filesystem::path& directory() const { return directory_; }
  // The files the constructor could not list, one line each, naming the file.
  const std::vector<std::string>& problems() const { return problems_; }

  std::filesystem::path pathOf(std::uint64_t id) const;

 private:
  // With mutex_ held: removes the oldest until the store is within its bounds.
  std::vector<std::uint64_t> applyRetention();
  // With mutex_ held: forgets patches_[index] and removes its file.
  void erase(std::size_t index);

  std::filesystem::path directory_;
  StoreLimits limits_;
  mutable std::mutex mutex_;
  std::vector<StoredPatch> patches_;  // ascending id
  std::uint64_t bytes_ = 0;
  std::uint64_t next_id_ = 1;
  std::vector<std::string> problems_;
};

}  // namespace gridscan::daemon

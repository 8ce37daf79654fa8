// PatchStore: the daemon's patches, spooled to a state directory as .gsp files, one a patch, named
// by id (<id, 12 digits>.gsp). A file is written atomically (a temporary name, fsync, rename, fsync
// of the directory), so a crash or SIGTERM at any moment leaves each patch whole or absent, and a
// restart lists every patch that was stored. The store is bounded in bytes and in count: adding a
// patch first removes the oldest (lowest id) until the new one fits both bounds.
//
// A recorded patch also keeps the frame set it was decoded from, beside it as the frame-set
// directory <id, 12 digits>.frames (pipeline/io/frame_set_file.h). The directory is written whole
// before the .gsp, and removed after it, so the .gsp is what commits both: a directory without its
// .gsp is the rest of an interrupted add or delete, removed at start. Its bytes count in the
// store's byte bound, and retention and delete remove it with its patch.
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
#include "pipeline/decode/frame_set.h"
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
  bool frame_set = false;             // a recorded patch: its frame set is stored beside it
  std::uint64_t frame_set_bytes = 0;  // the frame-set directory's files' sizes
};

// A stored frame set's files as they are on disk: frames.json first, then the others by name.
struct StoredFile {
  std::string name;
  std::string bytes;
};

// The result of add(): the stored patch, its encodings and the ids retention removed to make room.
struct AddResult {
  StoredPatch patch;
  EncodedPatch encoded;  // what was written
  // The patch encoded once more with add()'s `stream` options; absent without them.
  std::optional<EncodedPatch> stream;
  std::vector<std::uint64_t> removed;
};

class PatchStore {
 public:
  // Creates `directory` if missing, removes temporary files a killed writer left, and lists every
  // .gsp file by its header (checked: preamble, header checksum, sizes). A file that is not a
  // valid patch, or whose id differs from its name, is left where it is, untouched, and named in
  // problems(). Throws gridscan::Error naming the directory when it cannot be made or read.
  PatchStore(std::filesystem::path directory, StoreLimits limits);

  // Gives the patch the next id (one past the highest ever given), writes it (and `frames`, when
  // given, as its frame set, its metadata's patch_id the patch's), then removes the oldest patches
  // until the store is within both bounds again. Throws gridscan::Error when the patch (with its
  // frame set) alone is larger than max_bytes or a write fails; the store then lists what it did
  // before, and the id is used up. The files are written outside the lock, so that listing and
  // reading go on meanwhile; the patch is listed once both are whole. `stream`: options for a
  // second encoding of the patch, its id set, for a stream that sends other bytes than the file's.
  AddResult add(DepthPatch patch, const GspOptions& options = {},
                std::optional<FrameSet> frames = std::nullopt,
                const std::optional<GspOptions>& stream = std::nullopt);

  std::vector<StoredPatch> list() const;  // ascending id
  std::optional<StoredPatch> find(std::uint64_t id) const;
  // The file of a stored patch, decoded (every checksum checked); std::nullopt for an unknown id.
  std::optional<DepthPatch> read(std::uint64_t id) const;
  // Its header and payloads as stored, for the wire; std::nullopt for an unknown id.
  std::optional<EncodedPatch> readEncoded(std::uint64_t id) const;
  // The files of a stored patch's frame set; std::nullopt for an unknown id or a patch without one.
  std::optional<std::vector<StoredFile>> readFrameSetFiles(std::uint64_t id) const;
  // False for an unknown id. Removes the patch's frame set too.
  bool remove(std::uint64_t id);

  std::uint64_t bytes() const;
  std::size_t count() const;
  const StoreLimits& limits() const { return limits_; }
  const std::filesystem::path& directory() const { return directory_; }
  // The files the constructor could not list, one line each, naming the file.
  const std::vector<std::string>& problems() const { return problems_; }

  std::filesystem::path pathOf(std::uint64_t id) const;
  std::filesystem::path framesPathOf(std::uint64_t id) const;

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

#include "daemon/store/patch_store.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <string_view>
#include <system_error>
#include <utility>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/frame_set_file.h"
#include "pipeline/io/gsp_file.h"

namespace gridscan::daemon {
namespace {

constexpr int kIdDigits = 12;
constexpr std::string_view kFramesSuffix = ".frames";
// The highest id given out, so that a restart never gives it again.
constexpr const char* kLastIdFile = "last_id";

StoredPatch entryOf(const GspHeader& header, std::uint64_t bytes) {
  StoredPatch p;
  p.id = header.metadata.patch_id;
  p.metadata = header.metadata;
  p.width = header.camera.width;
  p.height = header.camera.height;
  p.valid_count = header.valid_count;
  for (const GspChannel& c : header.channels) p.channels.push_back(gspChannelName(c.name));
  p.bytes = bytes;
  return p;
}

// The id a spool entry's name gives, or nullopt for a name that is not <12 digits><suffix>.
std::optional<std::uint64_t> idOfName(const std::string& name, std::string_view suffix = ".gsp") {
  if (name.size() != kIdDigits + suffix.size() || !name.ends_with(suffix)) return std::nullopt;
  std::uint64_t id = 0;
  const auto [end, ec] = std::from_chars(name.data(), name.data() + kIdDigits, id);
  if (ec != std::errc() || end != name.data() + kIdDigits) return std::nullopt;
  return id;
}

// The sizes of the regular files in `dir` (a frame set has no subdirectories).
std::uint64_t directoryBytes(const std::filesystem::path& dir) {
  std::uint64_t bytes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.is_regular_file()) bytes += entry.file_size();
  return bytes;
}

}  // namespace

PatchStore::PatchStore(std::filesystem::path directory, StoreLimits limits)
    : directory_(std::move(directory)), limits_(limits) {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) throw Error(directory_.string() + ": cannot create the store directory: " + ec.message());
  std::filesystem::directory_iterator it(directory_, ec);
  if (ec) throw Error(directory_.string() + ": cannot read the store directory: " + ec.message());
  std::vector<std::pair<std::uint64_t, std::filesystem::path>> frame_sets;
  for (const auto& entry : it) {
    const std::string name = entry.path().filename().string();
    // StagedFile's temporaries and writeFrameSet's staging directories (.<name>.tmp-<pid>-<n>): a
    // writer killed before its rename.
    if (name.starts_with(".") && name.find(".tmp-") != std::string::npos) {
      std::filesystem::remove_all(entry.path(), ec);
      continue;
    }
    if (const auto id = idOfName(name, kFramesSuffix); id && entry.is_directory(ec)) {
      frame_sets.emplace_back(*id, entry.path());
      continue;
    }
    if (!name.ends_with(".gsp")) continue;
    try {
      const GspHeader header = readPatchFileHeader(entry.path());
      const std::optional<std::uint64_t> id = idOfName(name);
      if (!id || *id != header.metadata.patch_id)
        throw Error(entry.path().string() + ": its patch_id " +
                    std::to_string(header.metadata.patch_id) + " is not its name's");
      patches_.push_back(entryOf(header, entry.file_size()));
    } catch (const Error& e) {
      problems_.emplace_back(e.what());
    } catch (const std::filesystem::filesystem_error& e) {
      problems_.emplace_back(entry.path().string() + ": " + e.what());
    }
  }
  std::sort(patches_.begin(), patches_.end(),
            [](const StoredPatch& a, const StoredPatch& b) { return a.id < b.id; });
  for (const auto& [id, path] : frame_sets) {
    const auto it =
        std::lower_bound(patches_.begin(), patches_.end(), id,
                         [](const StoredPatch& p, std::uint64_t i) { return p.id < i; });
    if (it != patches_.end() && it->id == id) {
      try {
        it->frame_set_bytes = directoryBytes(path);
        it->frame_set = true;
      } catch (const std::filesystem::filesystem_error& e) {
        problems_.emplace_back(path.string() + ": " + e.what());
      }
    } else if (!std::filesystem::exists(pathOf(id), ec)) {
      // Written by an add killed before its .gsp, or left by a delete killed after it: never
      // listed, or no longer.
      std::filesystem::remove_all(path, ec);
      syncDirectory(directory_);
    }
    // Else its .gsp could not be listed: both are left as they are, the .gsp named in problems().
  }
  for (const StoredPatch& p : patches_) bytes_ += p.bytes + p.frame_set_bytes;
  if (!patches_.empty()) next_id_ = patches_.back().id + 1;
  // Ids are never reused, even after the newest patches were deleted: a client may hold one.
  const std::filesystem::path last = directory_ / kLastIdFile;
  if (std::filesystem::exists(last, ec)) {
    const std::string text = readFile(last, 64, "a last-id file");
    std::uint64_t id = 0;
    const auto [end, parse_ec] = std::from_chars(text.data(), text.data() + text.size(), id);
    if (parse_ec != std::errc() || (end != text.data() + text.size() && *end != '\n'))
      throw Error(last.string() + ": not a patch id (" + text + ")");
    next_id_ = std::max(next_id_, id + 1);
  }
}

std::filesystem::path PatchStore::pathOf(std::uint64_t id) const {
  char name[kIdDigits + 8];
  std::snprintf(name, sizeof name, "%012llu.gsp", static_cast<unsigned long long>(id));
  return directory_ / name;
}

std::filesystem::path PatchStore::framesPathOf(std::uint64_t id) const {
  return pathOf(id).replace_extension(kFramesSuffix);
}

AddResult PatchStore::add(DepthPatch patch, const GspOptions& options,
                          std::optional<FrameSet> frames, const std::optional<GspOptions>& stream) {
  std::uint64_t id = 0;
  {
    std::lock_guard lock(mutex_);
    id = next_id_++;
    writeFileAtomically(directory_ / kLastIdFile, std::to_string(id) + "\n");
  }
  const std::string what = "patch of scan " + std::to_string(patch.metadata().scan_id) + " view " +
                           std::to_string(patch.metadata().view);
  const auto checkBound = [&](std::uint64_t bytes, const char* of) {
    if (bytes > limits_.max_bytes)
      throw Error(what + ": " + std::to_string(bytes) + " bytes" + of +
                  ", more than the store's bound of " + std::to_string(limits_.max_bytes) +
                  " (store.max_bytes)");
  };
  patch.metadata().patch_id = id;
  AddResult result;
  result.encoded = encodePatch(patch, options);
  // Before anything is written, so that an encoding refused leaves nothing behind.
  if (stream) result.stream = encodePatch(patch, *stream);
  const std::uint64_t bytes = encodedPatchFileBytes(result.encoded);
  checkBound(bytes, "");
  std::uint64_t frame_bytes = 0;
  std::error_code ec;
  try {
    if (frames) {
      frames->metadata.patch_id = id;
      writeFrameSet(framesPathOf(id), *frames);
      frame_bytes = directoryBytes(framesPathOf(id));
      checkBound(bytes + frame_bytes, " with its frame set");
    }
    writeEncodedPatchFile(pathOf(id), result.encoded);
  } catch (...) {
    std::filesystem::remove_all(framesPathOf(id), ec);
    throw;
  }
  result.patch = entryOf(parseGspHeader(result.encoded.header, "the patch just encoded"), bytes);
  result.patch.frame_set = frames.has_value();
  result.patch.frame_set_bytes = frame_bytes;
  std::lock_guard lock(mutex_);
  patches_.insert(std::upper_bound(patches_.begin(), patches_.end(), id,
                                   [](std::uint64_t i, const StoredPatch& p) { return i < p.id; }),
                  result.patch);
  bytes_ += bytes + frame_bytes;
  result.removed = applyRetention();
  return result;
}

std::vector<std::uint64_t> PatchStore::applyRetention() {
  std::vector<std::uint64_t> removed;
  while (patches_.size() > 1 &&
         (bytes_ > limits_.max_bytes || patches_.size() > limits_.max_patches)) {
    removed.push_back(patches_.front().id);
    erase(0);
  }
  return removed;
}

void PatchStore::erase(std::size_t index) {
  const StoredPatch patch = patches_[index];
  bytes_ -= patch.bytes + patch.frame_set_bytes;
  patches_.erase(patches_.begin() + std::ptrdiff_t(index));
  std::error_code ec;
  // The .gsp first: a delete cut short leaves a frame set without it, which a restart removes.
  std::filesystem::remove(pathOf(patch.id), ec);
  syncDirectory(directory_);
  if (patch.frame_set) {
    std::filesystem::remove_all(framesPathOf(patch.id), ec);
    syncDirectory(directory_);
  }
}

std::vector<StoredPatch> PatchStore::list() const {
  std::lock_guard lock(mutex_);
  return patches_;
}

std::optional<StoredPatch> PatchStore::find(std::uint64_t id) const {
  std::lock_guard lock(mutex_);
  const auto it = std::lower_bound(patches_.begin(), patches_.end(), id,
                                   [](const StoredPatch& p, std::uint64_t i) { return p.id < i; });
  if (it == patches_.end() || it->id != id) return std::nullopt;
  return *it;
}

// Reads outside the lock, so that a large read does not hold up the acquisition; a patch removed
// meanwhile is then simply not found.
std::optional<DepthPatch> PatchStore::read(std::uint64_t id) const {
  if (!find(id)) return std::nullopt;
  std::error_code ec;
  if (!std::filesystem::exists(pathOf(id), ec)) return std::nullopt;
  return readPatchFile(pathOf(id));
}

std::optional<EncodedPatch> PatchStore::readEncoded(std::uint64_t id) const {
  if (!find(id)) return std::nullopt;
  std::error_code ec;
  if (!std::filesystem::exists(pathOf(id), ec)) return std::nullopt;
  return readEncodedPatchFile(pathOf(id));
}

std::optional<std::vector<StoredFile>> PatchStore::readFrameSetFiles(std::uint64_t id) const {
  const std::optional<StoredPatch> entry = find(id);
  if (!entry || !entry->frame_set) return std::nullopt;
  const std::filesystem::path dir = framesPathOf(id);
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return std::nullopt;
  std::vector<StoredFile> files;
  // Outside the lock, as read(): a patch deleted meanwhile is then not found.
  try {
    for (const auto& file : std::filesystem::directory_iterator(dir))
      if (file.is_regular_file())
        files.push_back({file.path().filename().string(), readFile(file.path())});
  } catch (const std::exception& e) {
    if (!find(id)) return std::nullopt;
    throw Error(dir.string() + ": cannot read the frame set: " + e.what());
  }
  std::sort(files.begin(), files.end(), [](const StoredFile& a, const StoredFile& b) {
    return std::pair(a.name != "frames.json", a.name) < std::pair(b.name != "frames.json", b.name);
  });
  return files;
}

bool PatchStore::remove(std::uint64_t id) {
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < patches_.size(); ++i)
    if (patches_[i].id == id) {
      erase(i);
      return true;
    }
  return false;
}

std::uint64_t PatchStore::bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

std::size_t PatchStore::count() const {
  std::lock_guard lock(mutex_);
  return patches_.size();
}

}  // namespace gridscan::daemon

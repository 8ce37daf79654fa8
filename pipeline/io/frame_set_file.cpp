#include "pipeline/io/frame_set_file.h"

#include <fcntl.h>

#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <set>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/checksum.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/model_json.h"
#include "pipeline/io/png_image.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

// The CRC-32 covers the samples as stored in memory: row-major, 16-bit samples little-endian.
static_assert(std::endian::native == std::endian::little, "frame CRCs assume little-endian");

constexpr const char* kFormat = "gridscan-frames";
constexpr int kVersion = 1;
constexpr const char* kJsonName = "frames.json";

std::string hex8(std::uint32_t value) {
  char text[9];
  std::snprintf(text, sizeof text, "%08x", value);
  return text;
}

std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::uint32_t frameCrc(const FrameImage& frame) {
  return std::visit([](const auto& image) { return crc32(image.data(), image.bytes()); }, frame);
}

std::string frameName(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%02d.png", k);
  return name;
}

// ---- writing ----

// Removes a directory tree on scope exit unless released.
class TreeGuard {
 public:
  explicit TreeGuard(fs::path path) : path_(std::move(path)) {}
  TreeGuard(const TreeGuard&) = delete;
  TreeGuard& operator=(const TreeGuard&) = delete;
  ~TreeGuard() {
    if (path_.empty()) return;
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  void release() { path_.clear(); }

 private:
  fs::path path_;
};

// The destination as a plain path with a file name ("out/sim/" -> "out/sim").
fs::path destination(const fs::path& dir) {
  fs::path target = dir.lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..")
    throw Error(dir.string() + ": name the frame-set directory itself, not \".\" or \"..\"");
  return target;
}

// Throws unless `target` is absent, an empty directory or a frame set. Returns whether it exists.
bool checkReplaceable(const fs::path& target) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(target, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw Error(target.string() + ": cannot stat: " + ec.message());
  if (!fs::exists(status)) return false;
  if (!fs::is_directory(status))
    throw Error(target.string() + ": exists and is not a directory; not replacing it");
  if (fs::is_regular_file(target / kJsonName, ec)) return true;
  if (fs::is_empty(target, ec) && !ec) return true;
  throw Error(target.string() + ": exists and is not a frame set (no " + kJsonName +
              ") nor empty; not replacing it");
}

// Puts the complete directory `temp` in the place of `target`. An existing target is exchanged
// with it atomically where the file system can (renameat2 RENAME_EXCHANGE), else moved aside
// first (and moved back if the second rename fails); the old tree is then removed.
void replaceDirectory(const fs::path& temp, const fs::path& target, bool exists) {
  const std::string name = target.string();
  if (!exists) {
    if (::rename(temp.c_str(), target.c_str()) != 0)
      throw Error(name + ": cannot rename the new frame set into place: " + std::strerror(errno));
    return;
  }
  if (::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
    // `temp` now holds the old frame set.
    std::error_code ignored;
    fs::remove_all(temp, ignored);
    return;
  }
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
    throw Error(name + ": cannot replace: " + std::strerror(errno));
  const fs::path old = temp.string() + "-old";
  if (::rename(target.c_str(), old.c_str()) != 0)
    throw Error(name + ": cannot move the old frame set aside: " + std::strerror(errno));
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    const int error = errno;
    ::rename(old.c_str(), target.c_str());
    throw Error(name + ": cannot rename the new frame set into place: " + std::strerror(error));
  }
  std::error_code ignored;
  fs::remove_all(old, ignored);
}

// ---- reading ----

// Checks the PNG's IHDR against frames.json before anything is decoded; decodePng8/16 check the
// rest (grayscale, the bit depth).
void checkPngSize(std::span<const std::uint8_t> bytes, const std::string& what, int width,
                  int height) {
  const PngHeader header = readPngHeader(bytes, what);
  if (header.width != std::uint32_t(width) || header.height != std::uint32_t(height))
    throw Error(what + ": the image is " + std::to_string(header.width) + "x" +
                std::to_string(header.height) + ", " + kJsonName + " says " +
                sizeText(width, height));
}

void checkFileName(JsonFields& entry, const std::string& name) {
  const bool plain = !name.empty() && name != "." && name != ".." &&
                     name.find('/') == std::string::npos && name.find('\0') == std::string::npos;
  if (!plain) entry.fail("file", "\"" + name + "\" is not a plain file name in the directory");
  if (name.size() < 5 || name.compare(name.size() - 4, 4, ".png") != 0)
    entry.fail("file", "\"" + name + "\" is not a .png file");
}

std::uint32_t parseCrc(JsonFields& entry) {
  const std::string text = entry.string("crc32");
  bool ok = text.size() == 8;
  std::uint32_t value = 0;
  for (const char c : text) {
    int digit = -1;
    if (c >= '0' && c <= '9') digit = c - '0';
    if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
    if (c >= 'A' && c <= 'F') digit = c - 'A' + 10;
    if (digit < 0) ok = false;
    value = value << 4 | std::uint32_t(digit < 0 ? 0 : digit);
  }
  if (!ok) entry.fail("crc32", "expected 8 hex digits, got \"" + text + "\"");
  return value;
}

// metadata.pattern must name the frame set's sequence (an empty one stands for it when writing).
bool patternMatches(const std::string& pattern, const PatternSequence& sequence) {
  try {
    return PatternSequence::parse(pattern) == sequence;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace

void writeFrameSet(const std::filesystem::path& dir, const FrameSet& frames) {
  writeFrameSet(dir, frames, {});
}

void writeFrameSet(const std::filesystem::path& dir, const FrameSet& frames,
                   const std::function<void(const std::filesystem::path& staging)>& extra) {
  const fs::path target = destination(dir);
  const std::string what = "frame set " + target.string();
  frames.validate(what);
  if (!frames.metadata.pattern.empty() && !patternMatches(frames.metadata.pattern, frames.sequence))
    throw Error(what + ": metadata.pattern \"" + frames.metadata.pattern +
                "\" is not the sequence \"" + frames.sequence.text() + "\"");
  checkReplaceable(target);
  if (target.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec) throw Error(target.string() + ": cannot create the parent directory: " + ec.message());
  }

  const fs::path temp = makeStagingDirectory(target);
  TreeGuard guard(temp);
  Json list = Json::array();
  for (int k = 0; k < int(frames.frames.size()); ++k) {
    const FrameImage& frame = frames.frames[std::size_t(k)];
    const std::string name = frameName(k);
    std::visit([&](const auto& image) { writePng(temp / name, image); }, frame);
    list.push_back({{"file", name}, {"pattern", k}, {"crc32", hex8(frameCrc(frame))}});
  }
  PatchMetadata metadata = frames.metadata;
  metadata.pattern = frames.sequence.text();
  const Json document = {{"format", kFormat},
                         {"version", kVersion},
                         {"sequence", frames.sequence.text()},
                         {"bit_depth", frames.bit_depth},
                         {"width", frames.width()},
                         {"height", frames.height()},
                         {"metadata", toJson(metadata)},
                         {"frames", list}};
  const std::string text = document.dump(2) + "\n";
  writeFileAtomically(temp / kJsonName, text);
  if (extra) extra(temp);
  syncDirectory(temp);

  // Checked again just before the swap: something may have appeared meanwhile.
  const bool exists = checkReplaceable(target);
  replaceDirectory(temp, target, exists);
  guard.release();
  syncDirectory(target.has_parent_path() ? target.parent_path() : fs::path("."));
}

FrameSet readFrameSet(const std::filesystem::path& dir) {
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw Error(dir.string() + ": cannot stat: " + ec.message());
  if (!fs::exists(status)) throw Error(dir.string() + ": no such frame-set directory");
  if (!fs::is_directory(status))
    throw Error(dir.string() + ": not a directory (a frame set is a directory with " + kJsonName +
                ")");
  return readFrameSet(FrameSetFiles{dir.string(),
                                    [&](const std::string& name, std::uint64_t max_bytes,
                                        std::string_view kind) -> std::optional<std::string> {
                                      const fs::path path = dir / name;
                                      std::error_code missing;
                                      if (!fs::exists(fs::symlink_status(path, missing)))
                                        return std::nullopt;
                                      return readFile(path, max_bytes, kind);
                                    }});
}

FrameSet readFrameSet(const FrameSetFiles& files) {
  const fs::path dir = files.what;
  const fs::path json_path = dir / kJsonName;
  const std::optional<std::string> json_text =
      files.read(kJsonName, kFrameSetJsonMaxBytes, "a frames.json");
  if (!json_text)
    throw Error(json_path.string() + ": missing; " + files.what + " is not a frame set");
  const std::string what = json_path.string();
  const Json document = parseJson(*json_text, what);

  JsonFields root(document, what, "");
  root.formatVersion(kFormat, kVersion, kVersion);
  FrameSet set;
  {
    const std::string text = root.string("sequence");
    try {
      set.sequence = PatternSequence::parse(text);
    } catch (const Error& e) {
      root.fail("sequence", e.what());
    }
  }
  set.bit_depth = int(root.integer("bit_depth", 8, 16));
  const int width = int(root.integer("width", 1, 32768));
  const int height = int(root.integer("height", 1, 32768));
  set.metadata = metadataFromJson(root.object("metadata"));
  if (!patternMatches(set.metadata.pattern, set.sequence))
    throw Error(what + ": field \"metadata.pattern\": \"" + set.metadata.pattern +
                "\" is not the sequence \"" + set.sequence.text() + "\"");
  set.metadata.pattern = set.sequence.text();
  const Json& list = root.array("frames");
  root.finish();
  if (int(list.size()) != set.sequence.count())
    root.fail("frames", std::to_string(list.size()) + " frames listed, but the sequence has " +
                            std::to_string(set.sequence.count()) + " patterns");

  struct Entry {
    std::string file;
    std::uint32_t crc;
  };
  std::vector<Entry> entries;
  std::set<std::string> names;
  for (std::size_t k = 0; k < list.size(); ++k) {
    JsonFields entry(list[k], what, "frames[" + std::to_string(k) + "]");
    const std::string file = entry.string("file");
    checkFileName(entry, file);
    if (!names.insert(file).second) entry.fail("file", "\"" + file + "\" is listed twice");
    if (const std::int64_t pattern = entry.integer("pattern", 0, INT32_MAX);
        pattern != std::int64_t(k))
      entry.fail("pattern", "expected " + std::to_string(k) + " (frames are listed in the " +
                                "sequence's order), got " + std::to_string(pattern));
    const std::uint32_t crc = parseCrc(entry);
    entry.finish();
    entries.push_back({file, crc});
  }

  const bool eight = set.bit_depth == 8;
  const std::size_t raw_bytes = std::size_t(width) * std::size_t(height) * (eight ? 1 : 2);
  const std::size_t max_png_bytes = 2 * raw_bytes + (1 << 20);
  const unsigned max_sample = (1u << set.bit_depth) - 1;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const std::string png = (dir / entries[k].file).string();
    const std::optional<std::string> file =
        files.read(entries[k].file, max_png_bytes, "a frame PNG of this size");
    if (!file) throw Error(png + ": missing (frame " + std::to_string(k) + " of " + what + ")");
    const std::span<const std::uint8_t> bytes = asBytes(*file);
    checkPngSize(bytes, png, width, height);
    FrameImage frame =
        eight ? FrameImage(decodePng8(bytes, png)) : FrameImage(decodePng16(bytes, png));
    if (const std::uint32_t crc = frameCrc(frame); crc != entries[k].crc)
      throw Error(png + ": the samples' CRC-32 is " + hex8(crc) + ", " + kJsonName + " says " +
                  hex8(entries[k].crc) + " (the file was changed or damaged)");
    if (!eight && set.bit_depth < 16) {
      const Image16& image = std::get<Image16>(frame);
      for (std::size_t i = 0; i < image.size(); ++i)
        if (image[i] > max_sample)
          throw Error(png + ": pixel (" + std::to_string(i % std::size_t(width)) + ", " +
                      std::to_string(i / std::size_t(width)) + ") is " + std::to_string(image[i]) +
                      ", above the " + std::to_string(set.bit_depth) + "-bit maximum " +
                      std::to_string(max_sample));
    }
    set.frames.push_back(std::move(frame));
  }
  set.validate(files.what);
  return set;
}

}  // namespace gridscan

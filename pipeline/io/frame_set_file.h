// Frame-set directories: the raw camera frames of one pattern sequence with their metadata, saved
// for offline decoding (`gridscan decode DIR`). A directory holds
//   frames.json   {"format": "gridscan-frames", "version": 1, "sequence": "<PatternSequence text>",
//                  "bit_depth": 8, "width": 1280, "height": 1024, "metadata": {PatchMetadata},
//                  "frames": [{"file": "frame_00.png", "pattern": 0, "crc32": "1a2b3c4d"}, ...]}
//   frame_NN.png  one lossless grayscale PNG per pattern: 8-bit for bit_depth 8, else 16-bit
//                 holding the low bit_depth bits
// and may hold other files (the simulator puts its truth beside the frames); they are ignored.
// docs/formats.md is the specification.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "pipeline/decode/frame_set.h"

namespace gridscan {

// frames.json larger than this is rejected before it is read.
inline constexpr std::size_t kFrameSetJsonMaxBytes = 1 << 20;

// Validates the set (FrameSet::validate; a metadata.pattern that is neither empty nor the
// sequence is an error too), writes it into a new hidden directory beside `dir`
// (.<name>.tmp-<pid>-<n>) and renames that over `dir`. An existing `dir` must be an empty
// directory or a frame set (it has a frames.json); it is replaced as a whole, other files in it
// included. On failure the temporary directory is removed and an existing `dir` is left as it was.
// Missing parent directories are created. Throws gridscan::Error naming the path.
void writeFrameSet(const std::filesystem::path& dir, const FrameSet& frames);

// The same, and `extra` writes more files (e.g. the simulator's truth) into the temporary
// directory it is given before that is renamed into place, so they appear together with the
// frames or not at all. An exception from `extra` fails the write as above.
void writeFrameSet(const std::filesystem::path& dir, const FrameSet& frames,
                   const std::function<void(const std::filesystem::path& staging)>& extra);

// Reads and checks everything: frames.json (the JSON rules of docs/formats.md, format, version,
// sequence text, sizes, metadata, one frame entry per pattern in order), then each PNG (present,
// grayscale of the declared size and PNG bit depth, the CRC-32 of its samples, no sample above
// 2^bit_depth - 1). Throws gridscan::Error naming the file (frames.json or the PNG) and the
// problem. metadata.pattern is the sequence's text.
FrameSet readFrameSet(const std::filesystem::path& dir);

// Where a frame set's files come from when they are not a directory, e.g. the files of a set the
// daemon sent (docs/protocol.md, get_frames). `what` names the set in errors as a directory's path
// would ("<what>/frames.json: ..."); `read` gives the bytes of the file `name`, std::nullopt when
// there is none, and throws gridscan::Error naming it when it holds more than `max_bytes`.
struct FrameSetFiles {
  std::string what;
  std::function<std::optional<std::string>(const std::string& name, std::uint64_t max_bytes,
                                           std::string_view kind)>
      read;
};

// readFrameSet(dir) on files from elsewhere: the same checks and messages.
FrameSet readFrameSet(const FrameSetFiles& files);

}  // namespace gridscan

// A patch written in one of the formats the CLI offers (`pull --format`, `export --format`).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/depth_patch.h"

namespace gridscan::cli {

// The --format values, in the order --help lists them.
const std::vector<std::string>& patchFormats();

// Writes `patch` as `format` to `path` (whose extension the caller chose): gsp as stored, ply the
// grid triangulation's mesh, pcd the organized cloud, png the 16-bit depth with its
// `<stem>.camera.json` beside it. Every file is written atomically. Throws gridscan::Error naming
// the file, or the format when it is none of patchFormats().
void writePatchAs(const std::filesystem::path& path, const DepthPatch& patch,
                  const std::string& format);

}  // namespace gridscan::cli

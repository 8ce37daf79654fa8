#include "clients/cli/patch_export.h"

#include "pipeline/core/error.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/organized_export.h"
#include "pipeline/io/ply_export.h"
#include "pipeline/io/png_depth.h"

namespace gridscan::cli {

const std::vector<std::string>& patchFormats() {
  static const std::vector<std::string> formats = {"gsp", "ply", "pcd", "png"};
  return formats;
}

void writePatchAs(const std::filesystem::path& path, const DepthPatch& patch,
                  const std::string& format) {
  if (format == "gsp")
    writePatchFile(path, patch);
  else if (format == "ply")
    writePlyMesh(path, patch, triangulate(patch));
  else if (format == "pcd")
    writeOrganizedPcd(path, patch);
  else if (format == "png")
    writePngDepth(path, patch);
  else
    throw Error("format '" + format + "' is not one of gsp, ply, pcd, png");
}

}  // namespace gridscan::cli

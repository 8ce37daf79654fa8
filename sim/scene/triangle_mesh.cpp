#include "sim/scene/triangle_mesh.h"

#include <string>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::sim {

TriangleMesh meshFromPly(PlyData ply, std::string_view what) {
  for (std::size_t i = 0; i < ply.vertices.size(); ++i)
    if (!ply.vertices[i].allFinite())
      throw Error(std::string(what) + ": vertex " + std::to_string(i) +
                  " has a coordinate that is not finite");
  if (ply.faces.empty()) throw Error(std::string(what) + ": the mesh has no faces");
  return {std::move(ply.vertices), std::move(ply.faces)};
}

TriangleMesh loadPly(const std::filesystem::path& path) {
  return meshFromPly(readPly(path), path.string());
}

}  // namespace gridscan::sim

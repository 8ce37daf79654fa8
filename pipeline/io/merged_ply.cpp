#include "pipeline/io/merged_ply.h"

#include <Eigen/Core>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"

namespace gridscan {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the writer copies floats and ints as they lie in memory");

// Marks in `used` (resized to the patch) the pixels that the triangles of `cells` use.
void markUsed(const CellMesh& cells, std::vector<std::uint8_t>& used) {
  used.assign(std::size_t(cells.width) * std::size_t(cells.height), 0);
  forEachTriangle(cells,
                  [&](const GridMesh::Triangle& t) { used[t[0]] = used[t[1]] = used[t[2]] = 1; });
}

// Appends the bytes of `value` to `out`.
template <typename T>
void append(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

}  // namespace

void writeMergedPly(const std::filesystem::path& path, std::span<const DepthPatch> patches,
                    const MergedMesh& mesh) {
  const std::string name = path.string();
  if (mesh.patches.size() != patches.size())
    throw Error(name + ": the mesh has " + std::to_string(mesh.patches.size()) +
                " patches, the scan " + std::to_string(patches.size()));
  std::vector<std::uint8_t> used;
  std::uint64_t vertices = 0, faces = 0;
  for (std::size_t j = 0; j < patches.size(); ++j) {
    const CellMesh& cells = mesh.patches[j];
    if (cells.width != patches[j].width() || cells.height != patches[j].height())
      throw Error(name + ": the mesh of patch " + std::to_string(j) + " is " +
                  std::to_string(cells.width) + "x" + std::to_string(cells.height) +
                  ", the patch " + std::to_string(patches[j].width()) + "x" +
                  std::to_string(patches[j].height()));
    requireValidCodes(cells, (name + ": the mesh of patch " + std::to_string(j)).c_str());
    markUsed(cells, used);
    for (std::size_t k = 0; k < used.size(); ++k) {
      if (used[k] && std::isnan(patches[j].depth()[k]))
        throw Error(name + ": a triangle of patch " + std::to_string(j) + " uses pixel " +
                    std::to_string(k) + ", which has no point");
      vertices += used[k];
    }
    faces += triangleCount(cells);
    for (const SeamTriangle& seam : mesh.seams)
      for (const MeshVertex& vertex : seam)
        if (vertex.patch == j && !(vertex.pixel >= 0 && std::size_t(vertex.pixel) < used.size() &&
                                   used[std::size_t(vertex.pixel)]))
          throw Error(name + ": a seam triangle uses pixel " + std::to_string(vertex.pixel) +
                      " of patch " + std::to_string(j) + ", which no triangle of it uses");
  }
  for (const SeamTriangle& seam : mesh.seams)
    for (const MeshVertex& vertex : seam)
      if (vertex.patch >= patches.size())
        throw Error(name + ": a seam triangle uses patch " + std::to_string(vertex.patch) + " of " +
                    std::to_string(patches.size()));
  faces += mesh.seams.size();
  if (vertices > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
    throw Error(name + ": " + std::to_string(vertices) +
                " vertices, more than a PLY int index can address");

  StagedStream out(path);
  out.write(
      "ply\nformat binary_little_endian 1.0\ncomment gridscan merged mesh\n"
      "comment frame world\ncomment patches " +
      std::to_string(patches.size()) + "\nelement vertex " + std::to_string(vertices) +
      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
      std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n");
  // A row of records at a time.
  std::string chunk;
  for (std::size_t j = 0; j < patches.size(); ++j) {
    const DepthPatch& patch = patches[j];
    markUsed(mesh.patches[j], used);
    const Eigen::Matrix3f rotation = patch.pose().rotation.cast<float>();
    const Eigen::Vector3f translation = patch.pose().translation.cast<float>();
    for (int v = 0; v < patch.height(); ++v) {
      chunk.clear();
      for (int u = 0; u < patch.width(); ++u) {
        if (!used[std::size_t(v) * std::size_t(patch.width()) + std::size_t(u)]) continue;
        const Eigen::Vector3f p = rotation * patch.point(u, v) + translation;
        append(chunk, p.x()), append(chunk, p.y()), append(chunk, p.z());
      }
      out.write(chunk);
    }
  }
  std::vector<std::int32_t> index;
  std::vector<std::int32_t> seam_index(3 * mesh.seams.size());
  std::int32_t base = 0;
  for (std::size_t j = 0; j < patches.size(); ++j) {
    markUsed(mesh.patches[j], used);
    index.resize(used.size());
    for (std::size_t k = 0; k < used.size(); ++k) {
      index[k] = base;
      base += used[k];
    }
    chunk.clear();
    forEachTriangle(mesh.patches[j], [&](const GridMesh::Triangle& t) {
      append(chunk, std::uint8_t(3));
      append(chunk, index[t[0]]), append(chunk, index[t[1]]), append(chunk, index[t[2]]);
      if (chunk.size() >= (1u << 16)) {
        out.write(chunk);
        chunk.clear();
      }
    });
    out.write(chunk);
    for (std::size_t s = 0; s < mesh.seams.size(); ++s)
      for (int k = 0; k < 3; ++k)
        if (mesh.seams[s][k].patch == j)
          seam_index[3 * s + k] = index[std::size_t(mesh.seams[s][k].pixel)];
  }
  chunk.clear();
  for (std::size_t s = 0; s < mesh.seams.size(); ++s) {
    append(chunk, std::uint8_t(3));
    for (int k = 0; k < 3; ++k) append(chunk, seam_index[3 * s + k]);
    if (chunk.size() >= (1u << 16)) {
      out.write(chunk);
      chunk.clear();
    }
  }
  out.write(chunk);
  out.commit();
}

}  // namespace gridscan

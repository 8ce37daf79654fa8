#include "pipeline/io/ply_export.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little,
              "the writer copies floats and ints as they lie in memory");

using Face = std::array<std::uint32_t, 3>;

// The vertex properties. The flags, not the sizes, choose the header, so it follows the caller's
// options even with no vertices; a column that is written has one value per vertex.
struct VertexColumns {
  std::span<const Eigen::Vector3f> points;
  std::span<const Eigen::Vector3f> normals;
  std::span<const float> intensity;
  bool with_normals = false;
  bool with_intensity = false;
};

// Writes the whole file; the face element is written when `with_faces`, so a point cloud has none.
// The `face_count` faces come from for_each_face(emit), which calls emit(Face) for each in order,
// so a mesh whose faces are computed (a CellMesh's) needs no face list.
template <typename ForEachFace>
void writePly(const fs::path& path, const std::vector<std::string>& comments,
              const VertexColumns& columns, std::size_t face_count, bool with_faces,
              const ForEachFace& for_each_face) {
  const std::span<const Eigen::Vector3f> vertices = columns.points;
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& comment : comments) header += "comment " + comment + "\n";
  header += "element vertex " + std::to_string(vertices.size()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (columns.with_normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (columns.with_intensity) header += "property float intensity\n";
  if (with_faces) {
    header += "element face " + std::to_string(face_count) + "\n";
    header += "property list uchar int vertex_indices\n";
  }
  header += "end_header\n";

  std::size_t record = 3 * sizeof(float);
  if (columns.with_normals) record += 3 * sizeof(float);
  if (columns.with_intensity) record += sizeof(float);
  constexpr std::size_t kFaceRecord = 1 + 3 * sizeof(std::int32_t);
  std::vector<std::uint8_t> body(vertices.size() * record + face_count * kFaceRecord);
  std::uint8_t* out = body.data();
  const auto put = [&out](const void* data, std::size_t size) {
    std::memcpy(out, data, size);
    out += size;
  };
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    put(vertices[i].data(), 3 * sizeof(float));
    if (columns.with_normals) put(columns.normals[i].data(), 3 * sizeof(float));
    if (columns.with_intensity) put(&columns.intensity[i], sizeof(float));
  }
  for_each_face([&](const Face& face) {
    const std::uint8_t corners = 3;
    put(&corners, 1);
    for (const std::uint32_t index : face) {
      // The callers checked that every index fits an int.
      const auto i = std::int32_t(index);
      put(&i, sizeof(i));
    }
  });
  const std::span<const std::uint8_t> parts[] = {
      {reinterpret_cast<const std::uint8_t*>(header.data()), header.size()}, body};
  writeFileAtomically(path, parts);
}

// The faces of a list, for writePly.
auto facesOf(std::span<const Face> faces) {
  return [faces](const auto& emit) {
    for (const Face& face : faces) emit(face);
  };
}

// Collects the point, normal and intensity of chosen pixels of a patch, in the requested frame.
class PatchVertices {
 public:
  PatchVertices(const DepthPatch& patch, const PlyPointOptions& options, const std::string& what)
      : patch_(patch),
        options_(options),
        rotation_(patch.pose().rotation.cast<float>()),
        texture_(options.texture ? patch.texture() : nullptr) {
    const auto* grid = options.normals;
    if (grid && (grid->width() != patch.width() || grid->height() != patch.height()))
      throw Error(what + ": the normals grid is " + std::to_string(grid->width()) + "x" +
                  std::to_string(grid->height()) + " but the patch is " +
                  std::to_string(patch.width()) + "x" + std::to_string(patch.height()));
  }

  void add(int u, int v) {
    if (options_.world_frame)
      points.push_back(patch_.worldPoint(u, v).cast<float>());
    else
      points.push_back(patch_.point(u, v));
    if (options_.normals) {
      const Eigen::Vector3f normal = (*options_.normals)(u, v);
      normals.push_back(options_.world_frame ? Eigen::Vector3f(rotation_ * normal) : normal);
    }
    if (texture_) intensity.push_back((*texture_)(u, v));
  }

  VertexColumns columns() const {
    return {points, normals, intensity, options_.normals != nullptr, texture_ != nullptr};
  }

  std::vector<std::string> comments() const {
    const PatchMetadata& m = patch_.metadata();
    return {"gridscan units mm",
            std::string("frame ") + (options_.world_frame ? "world" : "camera"),
            "patch_id " + std::to_string(m.patch_id) + " scan_id " + std::to_string(m.scan_id) +
                " view " + std::to_string(m.view)};
  }

  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<float> intensity;

 private:
  const DepthPatch& patch_;
  const PlyPointOptions& options_;
  Eigen::Matrix3f rotation_;
  const Grid<float>* texture_;
};

std::string pixelName(std::size_t index, int width) {
  return "(" + std::to_string(index % std::size_t(width)) + ", " +
         std::to_string(index / std::size_t(width)) + ")";
}

constexpr std::size_t kMaxVertices = std::size_t(std::numeric_limits<std::int32_t>::max()) + 1;

// A mesh of pixel indices over `patch`, its `count` triangles from for_each_triangle(emit), which
// is run twice: once to find the pixels used, once to write the faces.
template <typename ForEachTriangle>
void writeGridMesh(const fs::path& path, const DepthPatch& patch, int mesh_width, int mesh_height,
                   std::size_t count, const ForEachTriangle& for_each_triangle,
                   const PlyPointOptions& options) {
  const std::string what = "PLY mesh export " + path.string();
  if (mesh_width != patch.width() || mesh_height != patch.height())
    throw Error(what + ": the mesh is for a " + std::to_string(mesh_width) + "x" +
                std::to_string(mesh_height) + " patch but the patch is " +
                std::to_string(patch.width()) + "x" + std::to_string(patch.height()));
  const std::size_t pixels = patch.depth().size();
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  // Pixel index -> vertex index; first only marks the pixels the triangles use.
  std::vector<std::uint32_t> vertex_of(pixels, kUnused);
  std::size_t t = 0;
  for_each_triangle([&](const Face& triangle) {
    for (const std::uint32_t p : triangle) {
      if (p >= pixels)
        throw Error(what + ": triangle " + std::to_string(t) + " refers to pixel index " +
                    std::to_string(p) + ", outside the " + std::to_string(patch.width()) + "x" +
                    std::to_string(patch.height()) + " patch");
      if (std::isnan(patch.depth()[p]))
        throw Error(what + ": triangle " + std::to_string(t) + " refers to pixel " +
                    pixelName(p, patch.width()) + ", which has no point");
      vertex_of[p] = 0;
    }
    ++t;
  });
  PatchVertices vertices(patch, options, what);
  for (std::size_t p = 0; p < pixels; ++p) {
    if (vertex_of[p] == kUnused) continue;
    if (vertices.points.size() == kMaxVertices) throw Error(what + ": too many vertices");
    vertex_of[p] = std::uint32_t(vertices.points.size());
    vertices.add(int(p % std::size_t(patch.width())), int(p / std::size_t(patch.width())));
  }
  writePly(path, vertices.comments(), vertices.columns(), count, true, [&](const auto& emit) {
    for_each_triangle([&](const Face& triangle) {
      emit(Face{vertex_of[triangle[0]], vertex_of[triangle[1]], vertex_of[triangle[2]]});
    });
  });
}

}  // namespace

void writePlyPoints(const std::filesystem::path& path, const DepthPatch& patch,
                    const PlyPointOptions& options) {
  const std::string what = "PLY point export " + path.string();
  PatchVertices vertices(patch, options, what);
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u)
      if (patch.valid(u, v)) vertices.add(u, v);
  writePly(path, vertices.comments(), vertices.columns(), 0, false, facesOf({}));
}

void writePlyMesh(const std::filesystem::path& path, const DepthPatch& patch, const GridMesh& mesh,
                  const PlyPointOptions& options) {
  writeGridMesh(path, patch, mesh.width, mesh.height, mesh.triangles.size(),
                facesOf(mesh.triangles), options);
}

void writePlyMesh(const std::filesystem::path& path, const DepthPatch& patch, const CellMesh& mesh,
                  const PlyPointOptions& options) {
  requireValidCodes(mesh, ("PLY mesh export " + path.string()).c_str());
  writeGridMesh(
      path, patch, mesh.width, mesh.height, triangleCount(mesh),
      [&mesh](const auto& emit) { forEachTriangle(mesh, emit); }, options);
}

void writePlyMesh(const std::filesystem::path& path, std::span<const Eigen::Vector3f> vertices,
                  std::span<const std::array<std::uint32_t, 3>> faces,
                  std::span<const Eigen::Vector3f> normals) {
  const std::string what = "PLY mesh export " + path.string();
  if (vertices.size() > kMaxVertices)
    throw Error(what + ": " + std::to_string(vertices.size()) +
                " vertices are more than an int index can address");
  if (!normals.empty() && normals.size() != vertices.size())
    throw Error(what + ": " + std::to_string(normals.size()) + " normals for " +
                std::to_string(vertices.size()) + " vertices");
  for (std::size_t t = 0; t < faces.size(); ++t)
    for (const std::uint32_t i : faces[t]) {
      if (i >= vertices.size())
        throw Error(what + ": face " + std::to_string(t) + " refers to vertex " +
                    std::to_string(i) + " of " + std::to_string(vertices.size()));
      if (!vertices[i].allFinite())
        throw Error(what + ": face " + std::to_string(t) + " refers to vertex " +
                    std::to_string(i) + ", which is not finite");
    }
  writePly(path, {"gridscan units mm"}, {vertices, normals, {}, !normals.empty(), false},
           faces.size(), true, facesOf(faces));
}

}  // namespace gridscan

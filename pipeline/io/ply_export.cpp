#include "pipeline/io/ply_export.h"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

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
void writePly(const fs::path& path, const std::vector<std::string>& comments,
              const VertexColumns& columns, std::span<const Face> faces, bool with_faces) {
  const std::span<const Eigen::Vector3f> vertices = columns.points;
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& comment : comments) header += "comment " + comment + "\n";
  header += "element vertex " + std::to_string(vertices.size()) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (columns.with_normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (columns.with_intensity) header += "property float intensity\n";
  if (with_faces) {
    header += "element face " + std::to_string(faces.size()) + "\n";
    header += "property list uchar int vertex_indices\n";
  }
  header += "end_header\n";

  std::size_t record = 3 * sizeof(float);
  if (columns.with_normals) record += 3 * sizeof(float);
  if (columns.with_intensity) record += sizeof(float);
  constexpr std::size_t kFaceRecord = 1 + 3 * sizeof(std::int32_t);
  std::vector<std::uint8_t> body(vertices.size() * record + faces.size() * kFaceRecord);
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
  for (const Face& face : faces) {
    const std::uint8_t corners = 3;
    put(&corners, 1);
    for (const std::uint32_t index : face) {
      // The callers checked that every index fits an int.
      const auto i = std::int32_t(index);
      put(&i, sizeof(i));
    }
  }
  const std::span<const std::uint8_t> parts[] = {
      {reinterpret_cast<const std::uint8_t*>(header.data()), header.size()}, body};
  writeFileAtomically(path, parts);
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

// ---- reading ----

enum class Scalar { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<Scalar> scalarNamed(std::string_view name) {
  if (name == "char" || name == "int8") return Scalar::kInt8;
  if (name == "uchar" || name == "uint8") return Scalar::kUint8;
  if (name == "short" || name == "int16") return Scalar::kInt16;
  if (name == "ushort" || name == "uint16") return Scalar::kUint16;
  if (name == "int" || name == "int32") return Scalar::kInt32;
  if (name == "uint" || name == "uint32") return Scalar::kUint32;
  if (name == "float" || name == "float32") return Scalar::kFloat32;
  if (name == "double" || name == "float64") return Scalar::kFloat64;
  return std::nullopt;
}

std::size_t sizeOf(Scalar s) {
  switch (s) {
    case Scalar::kInt8:
    case Scalar::kUint8:
      return 1;
    case Scalar::kInt16:
    case Scalar::kUint16:
      return 2;
    case Scalar::kInt32:
    case Scalar::kUint32:
    case Scalar::kFloat32:
      return 4;
    case Scalar::kFloat64:
      return 8;
  }
  return 0;
}

bool isInteger(Scalar s) {
  return s != Scalar::kFloat32 && s != Scalar::kFloat64;
}

template <typename T>
double loadAs(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return double(value);
}

// Every scalar type is exact in a double, so one loader serves coordinates and indices.
double load(Scalar s, const char* p) {
  switch (s) {
    case Scalar::kInt8:
      return loadAs<std::int8_t>(p);
    case Scalar::kUint8:
      return loadAs<std::uint8_t>(p);
    case Scalar::kInt16:
      return loadAs<std::int16_t>(p);
    case Scalar::kUint16:
      return loadAs<std::uint16_t>(p);
    case Scalar::kInt32:
      return loadAs<std::int32_t>(p);
    case Scalar::kUint32:
      return loadAs<std::uint32_t>(p);
    case Scalar::kFloat32:
      return loadAs<float>(p);
    case Scalar::kFloat64:
      return loadAs<double>(p);
  }
  return 0;
}

struct Property {
  std::string name;
  Scalar type = Scalar::kFloat32;  // the item type of a list
  bool list = false;
  Scalar count_type = Scalar::kUint8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

std::string readWholeFile(const fs::path& path) {
  InputFile file(path);
  std::string bytes(file.size(), '\0');
  file.read(bytes.data(), bytes.size());
  return bytes;
}

std::uint64_t parseCount(const std::string& text, const std::string& what) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    throw Error(what + ": element count \"" + text + "\" is not a number");
  return value;
}

std::vector<Element> parseHeader(std::string_view header, const std::string& what) {
  std::vector<Element> elements;
  bool have_format = false;
  std::istringstream lines{std::string(header)};
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3 || w[1] != "binary_little_endian" || w[2] != "1.0")
        throw Error(what + ": \"" + line + "\" is not supported (only binary_little_endian 1.0)");
      have_format = true;
    } else if (w[0] == "element" && w.size() == 3) {
      for (const Element& e : elements)
        if (e.name == w[1]) throw Error(what + ": element \"" + w[1] + "\" appears twice");
      elements.push_back({w[1], parseCount(w[2], what), {}});
    } else if (w[0] == "property" && !elements.empty() && (w.size() == 3 || w.size() == 5)) {
      Property p;
      const bool list = w.size() == 5 && w[1] == "list";
      const auto count_type = list ? scalarNamed(w[2]) : Scalar::kUint8;
      const auto type = scalarNamed(list ? w[3] : w[1]);
      if ((w.size() == 5 && !list) || !type || !count_type || (list && !isInteger(*count_type)))
        throw Error(what + ": bad property line \"" + line + "\"");
      elements.back().properties.push_back({w.back(), *type, list, *count_type});
    } else {
      throw Error(what + ": bad header line \"" + line + "\"");
    }
  }
  if (!have_format) throw Error(what + ": the header has no format line");
  return elements;
}

// Reads the scalar-only records of `e` at `offset`; `columns` are the names wanted, in order, and
// each gets its values, or nothing when the element lacks that property.
std::vector<std::optional<std::vector<float>>> readScalarRecords(
    const std::string& bytes, std::size_t& offset, const Element& e,
    const std::vector<std::string>& columns, const std::string& what) {
  std::size_t record = 0;
  std::vector<std::optional<std::size_t>> at(columns.size());
  std::vector<Scalar> type(columns.size());
  for (const Property& p : e.properties) {
    if (p.list)
      throw Error(what + ": list property \"" + p.name + "\" in element \"" + e.name +
                  "\" is not supported");
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (p.name == columns[c]) {
        at[c] = record;
        type[c] = p.type;
      }
    record += sizeOf(p.type);
  }
  if (record == 0 && e.count != 0)
    throw Error(what + ": element \"" + e.name + "\" has records but no properties");
  const std::size_t remaining = bytes.size() - offset;
  if (record != 0 && e.count > remaining / record)
    throw Error(what + ": element \"" + e.name + "\" declares " + std::to_string(e.count) +
                " records of " + std::to_string(record) + " bytes but only " +
                std::to_string(remaining) + " bytes follow (truncated?)");
  std::vector<std::optional<std::vector<float>>> values(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (at[c]) values[c].emplace(e.count);
  for (std::size_t i = 0; i < e.count; ++i, offset += record)
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (at[c]) (*values[c])[i] = float(load(type[c], bytes.data() + offset + *at[c]));
  return values;
}

std::vector<Face> readFaces(const std::string& bytes, std::size_t& offset, const Element& e,
                            const std::string& what) {
  if (e.properties.size() != 1 || !e.properties[0].list ||
      (e.properties[0].name != "vertex_indices" && e.properties[0].name != "vertex_index") ||
      !isInteger(e.properties[0].type))
    throw Error(what +
                ": the face element must have exactly one integer list property, "
                "vertex_indices");
  const Property& p = e.properties[0];
  const std::size_t count_size = sizeOf(p.count_type), index_size = sizeOf(p.type);
  // Only triangles are accepted, so every record has this size.
  const std::size_t record = count_size + 3 * index_size;
  const std::size_t remaining = bytes.size() - offset;
  if (e.count > remaining / record)
    throw Error(what + ": element \"face\" declares " + std::to_string(e.count) + " triangles of " +
                std::to_string(record) + " bytes but only " + std::to_string(remaining) +
                " bytes follow (truncated?)");
  std::vector<Face> faces(e.count);
  for (std::size_t i = 0; i < e.count; ++i) {
    const double n = load(p.count_type, bytes.data() + offset);
    if (n != 3)
      throw Error(what + ": face " + std::to_string(i) + " has " + std::to_string(std::int64_t(n)) +
                  " vertices; only triangles are supported");
    offset += count_size;
    for (int k = 0; k < 3; ++k, offset += index_size) {
      const double index = load(p.type, bytes.data() + offset);
      if (index < 0)
        throw Error(what + ": face " + std::to_string(i) + " has vertex index " +
                    std::to_string(std::int64_t(index)));
      faces[i][k] = std::uint32_t(index);
    }
  }
  return faces;
}

std::vector<Eigen::Vector3f> zip(const std::vector<float>& x, const std::vector<float>& y,
                                 const std::vector<float>& z) {
  std::vector<Eigen::Vector3f> v(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) v[i] = {x[i], y[i], z[i]};
  return v;
}

}  // namespace

void writePlyPoints(const std::filesystem::path& path, const DepthPatch& patch,
                    const PlyPointOptions& options) {
  const std::string what = "PLY point export " + path.string();
  PatchVertices vertices(patch, options, what);
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u)
      if (patch.valid(u, v)) vertices.add(u, v);
  writePly(path, vertices.comments(), vertices.columns(), {}, false);
}

void writePlyMesh(const std::filesystem::path& path, const DepthPatch& patch, const GridMesh& mesh,
                  const PlyPointOptions& options) {
  const std::string what = "PLY mesh export " + path.string();
  if (mesh.width != patch.width() || mesh.height != patch.height())
    throw Error(what + ": the mesh is for a " + std::to_string(mesh.width) + "x" +
                std::to_string(mesh.height) + " patch but the patch is " +
                std::to_string(patch.width()) + "x" + std::to_string(patch.height()));
  const std::size_t pixels = patch.depth().size();
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  // Pixel index -> vertex index; first only marks the pixels the triangles use.
  std::vector<std::uint32_t> vertex_of(pixels, kUnused);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (const std::uint32_t p : mesh.triangles[t]) {
      if (p >= pixels)
        throw Error(what + ": triangle " + std::to_string(t) + " refers to pixel index " +
                    std::to_string(p) + ", outside the " + std::to_string(patch.width()) + "x" +
                    std::to_string(patch.height()) + " patch");
      if (std::isnan(patch.depth()[p]))
        throw Error(what + ": triangle " + std::to_string(t) + " refers to pixel " +
                    pixelName(p, patch.width()) + ", which has no point");
      vertex_of[p] = 0;
    }
  PatchVertices vertices(patch, options, what);
  for (std::size_t p = 0; p < pixels; ++p) {
    if (vertex_of[p] == kUnused) continue;
    if (vertices.points.size() == kMaxVertices) throw Error(what + ": too many vertices");
    vertex_of[p] = std::uint32_t(vertices.points.size());
    vertices.add(int(p % std::size_t(patch.width())), int(p / std::size_t(patch.width())));
  }
  std::vector<Face> faces(mesh.triangles.size());
  for (std::size_t t = 0; t < faces.size(); ++t)
    for (int k = 0; k < 3; ++k) faces[t][k] = vertex_of[mesh.triangles[t][k]];
  writePly(path, vertices.comments(), vertices.columns(), faces, true);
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
  writePly(path, {"gridscan units mm"}, {vertices, normals, {}, !normals.empty(), false}, faces,
           true);
}

PlyData readPly(const std::filesystem::path& path) {
  const std::string what = "PLY file " + path.string();
  const std::string bytes = readWholeFile(path);
  if (!bytes.starts_with("ply\n")) throw Error(what + ": does not start with the line \"ply\"");
  constexpr std::string_view kEnd = "\nend_header\n";
  const std::size_t end = bytes.find(kEnd);
  if (end == std::string::npos) throw Error(what + ": the header has no end_header line");
  // The lines after "ply", each with its newline; `end` is the newline before end_header.
  const std::vector<Element> elements =
      parseHeader(std::string_view(bytes).substr(4, end - 3), what);

  PlyData data;
  bool have_vertices = false;
  std::size_t offset = end + kEnd.size();
  for (const Element& e : elements) {
    if (e.name == "vertex") {
      const auto c =
          readScalarRecords(bytes, offset, e, {"x", "y", "z", "nx", "ny", "nz", "intensity"}, what);
      if (!c[0] || !c[1] || !c[2]) throw Error(what + ": the vertex element lacks one of x, y, z");
      data.vertices = zip(*c[0], *c[1], *c[2]);
      if (c[3] && c[4] && c[5]) data.normals = zip(*c[3], *c[4], *c[5]);
      if (c[6]) data.intensity = *c[6];
      have_vertices = true;
    } else if (e.name == "face") {
      data.faces = readFaces(bytes, offset, e, what);
    } else {
      readScalarRecords(bytes, offset, e, {}, what);
    }
  }
  if (!have_vertices) throw Error(what + ": no vertex element");
  if (offset != bytes.size())
    throw Error(what + ": " + std::to_string(bytes.size() - offset) +
                " bytes after the last element");
  for (std::size_t t = 0; t < data.faces.size(); ++t)
    for (const std::uint32_t i : data.faces[t])
      if (i >= data.vertices.size())
        throw Error(what + ": face " + std::to_string(t) + " refers to vertex " +
                    std::to_string(i) + " of " + std::to_string(data.vertices.size()));
  return data;
}

}  // namespace gridscan

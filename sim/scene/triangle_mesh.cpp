#include "sim/scene/triangle_mesh.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "pipeline/core/error.h"

namespace gridscan::sim {
namespace {

enum class Type { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct TypeName {
  const char* name;
  Type type;
  int bytes;
};
constexpr TypeName kTypes[] = {
    {"char", Type::kInt8, 1},       {"int8", Type::kInt8, 1},       {"uchar", Type::kUint8, 1},
    {"uint8", Type::kUint8, 1},     {"short", Type::kInt16, 2},     {"int16", Type::kInt16, 2},
    {"ushort", Type::kUint16, 2},   {"uint16", Type::kUint16, 2},   {"int", Type::kInt32, 4},
    {"int32", Type::kInt32, 4},     {"uint", Type::kUint32, 4},     {"uint32", Type::kUint32, 4},
    {"float", Type::kFloat32, 4},   {"float32", Type::kFloat32, 4}, {"double", Type::kFloat64, 8},
    {"float64", Type::kFloat64, 8},
};

struct Property {
  std::string name;
  bool list = false;
  Type count_type = Type::kUint8;  // lists only
  Type type = Type::kFloat32;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

int typeBytes(Type type) {
  for (const TypeName& t : kTypes)
    if (t.type == type) return t.bytes;
  return 0;
}

bool isInteger(Type type) {
  return type != Type::kFloat32 && type != Type::kFloat64;
}

class Reader {
 public:
  Reader(std::string_view bytes, std::string_view what) : bytes_(bytes), what_(what) {}

  [[noreturn]] void fail(const std::string& problem) const {
    throw Error(std::string(what_) + ": " + problem);
  }

  TriangleMesh read() {
    readHeader();
    TriangleMesh mesh;
    for (const Element& element : elements_) {
      const bool is_vertex = element.name == "vertex", is_face = element.name == "face";
      if (is_vertex) {
        // A vertex takes at least one byte or token per property, which bounds what to reserve.
        mesh.vertices.reserve(std::size_t(std::min<std::uint64_t>(element.count, remaining())));
      }
      for (std::uint64_t i = 0; i < element.count; ++i) {
        Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
        for (std::size_t p = 0; p < element.properties.size(); ++p) {
          const Property& prop = element.properties[p];
          if (!prop.list) {
            const double value = scalar(prop.type, element, i);
            if (is_vertex && p == std::size_t(x_)) xyz.x() = value;
            if (is_vertex && p == std::size_t(y_)) xyz.y() = value;
            if (is_vertex && p == std::size_t(z_)) xyz.z() = value;
            continue;
          }
          const double n = scalar(prop.count_type, element, i);
          if (n < 0) fail("negative list length in " + element.name + " " + std::to_string(i));
          if (is_face && p == std::size_t(face_list_)) {
            readFace(mesh, element, prop.type, i, std::uint64_t(n));
          } else {
            for (std::uint64_t k = 0; k < std::uint64_t(n); ++k) scalar(prop.type, element, i);
          }
        }
        if (is_vertex) {
          if (!xyz.allFinite())
            fail("vertex " + std::to_string(i) + " has a coordinate that is not finite");
          mesh.vertices.push_back(xyz.cast<float>());
        }
      }
    }
    if (binary_ ? pos_ != bytes_.size() : nextToken(nullptr))
      fail("unexpected data after the last element");
    if (mesh.triangles.empty()) fail("the mesh has no faces");
    for (const auto& tri : mesh.triangles)
      for (std::uint32_t index : tri)
        if (index >= mesh.vertices.size())
          fail("a face refers to vertex " + std::to_string(index) + " of " +
               std::to_string(mesh.vertices.size()));
    return mesh;
  }

 private:
  std::uint64_t remaining() const { return bytes_.size() - pos_; }

  std::string_view headerLine() {
    const std::size_t end = bytes_.find('\n', pos_);
    if (end == std::string_view::npos) fail("the header has no end_header line");
    std::string_view line = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }

  Type parseType(const std::string& name) const {
    for (const TypeName& t : kTypes)
      if (name == t.name) return t.type;
    fail("unknown property type \"" + name + "\"");
  }

  void readHeader() {
    if (headerLine() != "ply") fail("not a PLY file (it must start with the line \"ply\")");
    bool have_format = false;
    while (true) {
      const std::string line(headerLine());
      std::istringstream words(line);
      std::string keyword;
      words >> keyword;
      if (keyword == "end_header") break;
      if (keyword == "comment" || keyword == "obj_info" || keyword.empty()) continue;
      if (keyword == "format") {
        std::string format, version;
        words >> format >> version;
        if (format == "ascii") {
          binary_ = false;
        } else if (format == "binary_little_endian") {
          binary_ = true;
        } else {
          fail("PLY format \"" + format +
               "\" is not supported (use ascii or binary_little_endian)");
        }
        if (version != "1.0") fail("PLY version \"" + version + "\" is not supported (use 1.0)");
        have_format = true;
      } else if (keyword == "element") {
        Element element;
        if (!(words >> element.name >> element.count))
          fail("malformed header line \"" + line + "\"");
        elements_.push_back(element);
      } else if (keyword == "property") {
        if (elements_.empty()) fail("a property comes before any element");
        Property prop;
        std::string type;
        words >> type;
        if (type == "list") {
          std::string count_type, item_type;
          words >> count_type >> item_type;
          prop.list = true;
          prop.count_type = parseType(count_type);
          prop.type = parseType(item_type);
          if (!isInteger(prop.count_type)) fail("a list count type must be an integer type");
        } else {
          prop.type = parseType(type);
        }
        if (!(words >> prop.name)) fail("malformed header line \"" + line + "\"");
        elements_.back().properties.push_back(prop);
      } else {
        fail("unknown header line \"" + line + "\"");
      }
    }
    if (!have_format) fail("the header has no format line");
    bool have_vertex = false, have_face = false;
    for (const Element& element : elements_) {
      if (element.name == "vertex") {
        have_vertex = true;
        for (std::size_t p = 0; p < element.properties.size(); ++p) {
          const Property& prop = element.properties[p];
          int* slot = prop.name == "x"   ? &x_
                      : prop.name == "y" ? &y_
                      : prop.name == "z" ? &z_
                                         : nullptr;
          if (slot && !prop.list) *slot = int(p);
        }
      } else if (element.name == "face") {
        have_face = true;
        for (std::size_t p = 0; p < element.properties.size() && face_list_ < 0; ++p)
          if (element.properties[p].list && (element.properties[p].name == "vertex_indices" ||
                                             element.properties[p].name == "vertex_index"))
            face_list_ = int(p);
      }
    }
    if (!have_vertex) fail("the header declares no vertex element");
    if (x_ < 0 || y_ < 0 || z_ < 0) fail("the vertex element lacks an x, y or z property");
    if (!have_face) fail("the header declares no face element");
    if (face_list_ < 0) fail("the face element has no vertex_indices list");
  }

  // Sets *token to the next whitespace-separated token, or returns false at the end.
  bool nextToken(std::string_view* token) {
    while (pos_ < bytes_.size() && std::strchr(" \t\r\n", bytes_[pos_])) ++pos_;
    if (pos_ >= bytes_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !std::strchr(" \t\r\n", bytes_[pos_])) ++pos_;
    if (token) *token = bytes_.substr(start, pos_ - start);
    return true;
  }

  double scalar(Type type, const Element& element, std::uint64_t index) {
    auto where = [&] { return element.name + " " + std::to_string(index); };
    if (!binary_) {
      std::string_view token;
      if (!nextToken(&token)) fail("the data ends inside " + where());
      double value = 0;
      const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
      if (ec != std::errc() || end != token.data() + token.size() ||
          (isInteger(type) && value != std::floor(value)))
        fail("bad number \"" + std::string(token) + "\" in " + where());
      return value;
    }
    const int size = typeBytes(type);
    if (remaining() < std::uint64_t(size)) fail("the data ends inside " + where());
    const char* p = bytes_.data() + pos_;
    pos_ += std::size_t(size);
    auto load = [p](auto value) {
      std::memcpy(&value, p, sizeof value);  // little-endian host, as the file
      return double(value);
    };
    switch (type) {
      case Type::kInt8:
        return load(std::int8_t());
      case Type::kUint8:
        return load(std::uint8_t());
      case Type::kInt16:
        return load(std::int16_t());
      case Type::kUint16:
        return load(std::uint16_t());
      case Type::kInt32:
        return load(std::int32_t());
      case Type::kUint32:
        return load(std::uint32_t());
      case Type::kFloat32:
        return load(float());
      case Type::kFloat64:
        return load(double());
    }
    return 0;
  }

  void readFace(TriangleMesh& mesh, const Element& element, Type type, std::uint64_t face,
                std::uint64_t n) {
    if (n < 3) fail("face " + std::to_string(face) + " has " + std::to_string(n) + " vertices");
    std::uint32_t first = 0, previous = 0;
    for (std::uint64_t k = 0; k < n; ++k) {
      const double value = scalar(type, element, face);
      if (value < 0 || value > std::numeric_limits<std::uint32_t>::max())
        fail("face " + std::to_string(face) + " has a negative or huge vertex index");
      const auto index = std::uint32_t(value);
      if (k == 0) first = index;
      if (k >= 2) mesh.triangles.push_back({first, previous, index});
      previous = index;
    }
  }

  std::string_view bytes_;
  std::string_view what_;
  std::size_t pos_ = 0;
  bool binary_ = false;
  std::vector<Element> elements_;
  int x_ = -1, y_ = -1, z_ = -1, face_list_ = -1;
};

}  // namespace

TriangleMesh parsePly(std::string_view bytes, std::string_view what) {
  return Reader(bytes, what).read();
}

TriangleMesh loadPly(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open the mesh file");
  std::ostringstream data;
  data << in.rdbuf();
  if (in.bad()) throw Error(path.string() + ": cannot read the mesh file");
  return parsePly(data.str(), path.string());
}

}  // namespace gridscan::sim

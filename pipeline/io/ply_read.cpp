#include "pipeline/io/ply_read.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"

namespace gridscan {
namespace {

static_assert(std::endian::native == std::endian::little,
              "binary values are copied as they lie in the file");

// Every PLY scalar is exact in a double, so one value type serves coordinates and indices.
template <typename T>
double load(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof value);
  return double(value);
}

struct ScalarType {
  std::string_view name;
  std::size_t bytes;
  double (*load)(const char*);
  bool integer;
  double min, max;  // the range of an integer type, which an ascii value must lie in
};

template <typename T>
constexpr ScalarType scalar(std::string_view name) {
  using Limits = std::numeric_limits<T>;
  return {name,
          sizeof(T),
          load<T>,
          Limits::is_integer,
          double(Limits::lowest()),
          double(Limits::max())};
}

// PLY's names and their sized aliases.
constexpr ScalarType kScalarTypes[] = {
    scalar<std::int8_t>("char"),     scalar<std::int8_t>("int8"),
    scalar<std::uint8_t>("uchar"),   scalar<std::uint8_t>("uint8"),
    scalar<std::int16_t>("short"),   scalar<std::int16_t>("int16"),
    scalar<std::uint16_t>("ushort"), scalar<std::uint16_t>("uint16"),
    scalar<std::int32_t>("int"),     scalar<std::int32_t>("int32"),
    scalar<std::uint32_t>("uint"),   scalar<std::uint32_t>("uint32"),
    scalar<float>("float"),          scalar<float>("float32"),
    scalar<double>("double"),        scalar<double>("float64"),
};

const ScalarType* scalarNamed(std::string_view name) {
  for (const ScalarType& t : kScalarTypes)
    if (t.name == name) return &t;
  return nullptr;
}

struct Property {
  std::string name;
  const ScalarType* type = nullptr;    // of the value, or of a list's items
  const ScalarType* length = nullptr;  // of a list's length; null for a scalar property
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  bool binary = false;
  std::vector<Element> elements;
  std::size_t body = 0;  // where the data starts
};

class Fail {
 public:
  explicit Fail(std::string_view what) : what_(what) {}
  [[noreturn]] void operator()(const std::string& problem) const {
    throw Error(what_ + ": " + problem);
  }

 private:
  std::string what_;
};

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

std::vector<std::string_view> wordsOf(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t at = 0;
  while (true) {
    at = line.find_first_not_of(" \t", at);
    if (at == std::string_view::npos) return words;
    const std::size_t end = std::min(line.find_first_of(" \t", at), line.size());
    words.push_back(line.substr(at, end - at));
    at = end;
  }
}

Header parseHeader(std::string_view bytes, const Fail& fail) {
  Header header;
  std::size_t pos = 0;
  // The next line without its "\n" or "\r\n"; nothing when no newline is left.
  const auto nextLine = [&]() -> std::optional<std::string_view> {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) return std::nullopt;
    std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    if (line.ends_with('\r')) line.remove_suffix(1);
    return line;
  };
  if (nextLine() != "ply") fail("not a PLY file (it must start with the line \"ply\")");
  bool have_format = false;
  while (true) {
    const std::optional<std::string_view> line = nextLine();
    if (!line) fail("the header has no end_header line");
    const std::string quoted = "\"" + std::string(*line) + "\"";
    const std::vector<std::string_view> w = wordsOf(*line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header" && w.size() == 1) break;
    if (w[0] == "format") {
      if (w.size() != 3 || have_format) fail("bad header line " + quoted);
      if (w[1] != "ascii" && w[1] != "binary_little_endian")
        fail("PLY format \"" + std::string(w[1]) +
             "\" is not supported (use ascii or binary_little_endian)");
      if (w[2] != "1.0")
        fail("PLY version \"" + std::string(w[2]) + "\" is not supported (use 1.0)");
      header.binary = w[1] == "binary_little_endian";
      have_format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) fail("bad header line " + quoted);
      Element element{std::string(w[1]), 0, {}};
      const auto [end, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), element.count);
      if (ec != std::errc() || end != w[2].data() + w[2].size())
        fail("element count \"" + std::string(w[2]) + "\" is not a number");
      for (const Element& e : header.elements)
        if (e.name == element.name) fail("element \"" + e.name + "\" appears twice");
      header.elements.push_back(std::move(element));
    } else if (w[0] == "property") {
      if (header.elements.empty()) fail("a property comes before any element");
      const bool list = w.size() == 5 && w[1] == "list";
      if (w.size() != 3 && !list) fail("bad property line " + quoted);
      Property property{std::string(w.back()), scalarNamed(w[list ? 3 : 1]), nullptr};
      if (list) {
        property.length = scalarNamed(w[2]);
        if (!property.length) fail("unknown property type \"" + std::string(w[2]) + "\"");
        if (!property.length->integer) fail("a list length type must be an integer type");
      }
      if (!property.type) fail("unknown property type \"" + std::string(w[list ? 3 : 1]) + "\"");
      Element& element = header.elements.back();
      for (const Property& p : element.properties)
        if (p.name == property.name)
          fail("property \"" + p.name + "\" appears twice in element \"" + element.name + "\"");
      element.properties.push_back(std::move(property));
    } else {
      fail("unknown header line " + quoted);
    }
  }
  if (!have_format) fail("the header has no format line");
  header.body = pos;
  return header;
}

// The data after the header, value by value.
class Body {
 public:
  Body(std::string_view bytes, bool binary, const Fail& fail)
      : bytes_(bytes), binary_(binary), fail_(fail) {}

  std::size_t remaining() const { return bytes_.size() - pos_; }
  bool binary() const { return binary_; }

  // One value of `type`, in record `index` of `element`.
  double value(const ScalarType& type, const Element& element, std::uint64_t index) {
    return binary_ ? binaryValue(type, element, index) : asciiValue(type, element, index);
  }

  // Passes over `n` values of `type`.
  void skip(const ScalarType& type, std::uint64_t n, const Element& element, std::uint64_t index) {
    reserve(type, n, element, index);
    if (binary_) {
      pos_ += std::size_t(n) * type.bytes;
      return;
    }
    for (std::uint64_t k = 0; k < n; ++k) asciiValue(type, element, index);
  }

  // Throws unless `n` values of `type` can still follow: each takes at least one byte, or one
  // character in ascii. So a huge list length fails here rather than in a long loop.
  void reserve(const ScalarType& type, std::uint64_t n, const Element& element,
               std::uint64_t index) const {
    if (n > remaining() / (binary_ ? type.bytes : 1)) endsInside(element, index);
  }

  // Whether only whitespace (ascii) or nothing (binary) is left.
  bool finished() {
    if (!binary_) skipSpace();
    return pos_ == bytes_.size();
  }

 private:
  [[noreturn]] void endsInside(const Element& element, std::uint64_t index) const {
    fail_("the data ends inside " + element.name + " " + std::to_string(index));
  }

  void skipSpace() {
    while (pos_ < bytes_.size() && isSpace(bytes_[pos_])) ++pos_;
  }

  double asciiValue(const ScalarType& type, const Element& element, std::uint64_t index) {
    skipSpace();
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !isSpace(bytes_[pos_])) ++pos_;
    if (pos_ == start) endsInside(element, index);
    const std::string_view token = bytes_.substr(start, pos_ - start);
    double value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    const bool number = ec == std::errc() && end == token.data() + token.size();
    if (!number ||
        (type.integer && (value != std::floor(value) || value < type.min || value > type.max)))
      fail_("bad " + std::string(type.name) + " \"" + std::string(token) + "\" in " + element.name +
            " " + std::to_string(index));
    return value;
  }

  double binaryValue(const ScalarType& type, const Element& element, std::uint64_t index) {
    if (remaining() < type.bytes) endsInside(element, index);
    const double value = type.load(bytes_.data() + pos_);
    pos_ += type.bytes;
    return value;
  }

  std::string_view bytes_;
  std::size_t pos_ = 0;
  bool binary_;
  const Fail& fail_;
};

// What the vertex element's properties feed.
enum Column { kX, kY, kZ, kNx, kNy, kNz, kIntensity, kColumns };
constexpr std::string_view kColumnNames[kColumns] = {"x", "y", "z", "nx", "ny", "nz", "intensity"};

class Reader {
 public:
  Reader(std::string_view bytes, std::string_view what)
      : fail_(what),
        header_(parseHeader(bytes, fail_)),
        body_(bytes.substr(header_.body), header_.binary, fail_) {}

  PlyData read() {
    findColumns();
    for (const Element& element : header_.elements) {
      checkCount(element);
      if (&element == vertex_) {
        data_.vertices.reserve(std::size_t(element.count));
        if (have_normals_) data_.normals.reserve(std::size_t(element.count));
        if (have_intensity_) data_.intensity.reserve(std::size_t(element.count));
      }
      if (&element == face_) data_.faces.reserve(std::size_t(element.count));
      for (std::uint64_t i = 0; i < element.count; ++i) readRecord(element, i);
    }
    if (!body_.finished()) fail_("unexpected data after the last element");
    return std::move(data_);
  }

 private:
  void findColumns() {
    for (const Element& element : header_.elements) {
      if (element.name == "vertex") vertex_ = &element;
      if (element.name == "face") face_ = &element;
    }
    if (!vertex_) fail_("the header declares no vertex element");
    column_.assign(vertex_->properties.size(), -1);
    bool have[kColumns] = {};
    for (std::size_t p = 0; p < vertex_->properties.size(); ++p)
      for (int c = 0; c < kColumns; ++c)
        if (vertex_->properties[p].name == kColumnNames[c] && !vertex_->properties[p].length) {
          column_[p] = c;
          have[c] = true;
        }
    if (!have[kX] || !have[kY] || !have[kZ])
      fail_("the vertex element lacks an x, y or z property");
    have_normals_ = have[kNx] && have[kNy] && have[kNz];
    have_intensity_ = have[kIntensity];
    if (!face_) return;
    for (std::size_t p = 0; p < face_->properties.size() && face_list_ < 0; ++p) {
      const Property& property = face_->properties[p];
      if (property.length && (property.name == "vertex_indices" || property.name == "vertex_index"))
        face_list_ = int(p);
    }
    if (face_list_ < 0) fail_("the face element has no vertex_indices list");
    if (!face_->properties[std::size_t(face_list_)].type->integer)
      fail_("the face element's " + face_->properties[std::size_t(face_list_)].name +
            " must be of an integer type");
  }

  // Throws unless the bytes left can hold the element's records, so that a huge count fails
  // before anything is allocated: a record takes at least its scalars' and list lengths' bytes
  // (one character each in ascii), and a polygon at least 3 indices.
  void checkCount(const Element& element) const {
    std::uint64_t least = 0;
    for (std::size_t p = 0; p < element.properties.size(); ++p) {
      const Property& property = element.properties[p];
      const bool polygon = &element == face_ && int(p) == face_list_;
      const std::uint64_t items = property.length ? (polygon ? 3 : 0) : 1;
      least += body_.binary() ? items * property.type->bytes : items;
      if (property.length) least += body_.binary() ? property.length->bytes : 1;
    }
    if (element.count == 0) return;
    if (least == 0)
      fail_("element \"" + element.name + "\" has " + std::to_string(element.count) +
            " records but no properties");
    if (element.count > body_.remaining() / least)
      fail_("element \"" + element.name + "\" declares " + std::to_string(element.count) +
            " records of at least " + std::to_string(least) + " bytes but only " +
            std::to_string(body_.remaining()) + " bytes follow (truncated?)");
  }

  void readRecord(const Element& element, std::uint64_t i) {
    const bool is_vertex = &element == vertex_;
    float row[kColumns] = {};
    for (std::size_t p = 0; p < element.properties.size(); ++p) {
      const Property& property = element.properties[p];
      if (!property.length) {
        const double value = body_.value(*property.type, element, i);
        if (is_vertex && column_[p] >= 0) row[column_[p]] = float(value);
        continue;
      }
      const double n = body_.value(*property.length, element, i);
      if (n < 0)
        fail_("negative list length " + std::to_string(std::int64_t(n)) + " in " + element.name +
              " " + std::to_string(i));
      if (&element == face_ && int(p) == face_list_)
        readPolygon(*property.type, std::uint64_t(n), i);
      else
        body_.skip(*property.type, std::uint64_t(n), element, i);
    }
    if (!is_vertex) return;
    data_.vertices.emplace_back(row[kX], row[kY], row[kZ]);
    if (have_normals_) data_.normals.emplace_back(row[kNx], row[kNy], row[kNz]);
    if (have_intensity_) data_.intensity.push_back(row[kIntensity]);
  }

  void readPolygon(const ScalarType& type, std::uint64_t n, std::uint64_t face) {
    const auto name = [face] { return "face " + std::to_string(face); };
    if (n < 3)
      fail_(name() + " has " + std::to_string(n) + " vertices (a polygon needs 3 or more)");
    body_.reserve(type, n, *face_, face);
    const std::uint64_t vertices = vertex_->count;
    std::uint32_t first = 0, previous = 0;
    for (std::uint64_t k = 0; k < n; ++k) {
      const double value = body_.value(type, *face_, face);
      if (value < 0) fail_(name() + " has vertex index " + std::to_string(std::int64_t(value)));
      if (value >= double(vertices) || value > std::numeric_limits<std::uint32_t>::max())
        fail_(name() + " refers to vertex " + std::to_string(std::uint64_t(value)) + " of " +
              std::to_string(vertices));
      const auto index = std::uint32_t(value);
      if (k == 0) first = index;
      if (k >= 2) data_.faces.push_back({first, previous, index});
      previous = index;
    }
  }

  Fail fail_;
  Header header_;
  Body body_;
  const Element* vertex_ = nullptr;
  const Element* face_ = nullptr;
  std::vector<int> column_;  // per vertex property: its Column, or -1
  bool have_normals_ = false;
  bool have_intensity_ = false;
  int face_list_ = -1;
  PlyData data_;
};

}  // namespace

PlyData parsePly(std::string_view bytes, std::string_view what) {
  return Reader(bytes, what).read();
}

PlyData readPly(const std::filesystem::path& path) {
  return parsePly(readFile(path), path.string());
}

}  // namespace gridscan

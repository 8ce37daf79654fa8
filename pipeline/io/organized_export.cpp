#include "pipeline/io/organized_export.h"

#include <Eigen/Geometry>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

static_assert(
    std::endian::native == std::endian::little,
    "PCD binary data is little-endian and the writer copies floats as they lie in memory");

// Shortest text that reads back as the same double.
std::string number(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof(text), value);
  return std::string(text, result.ptr);
}

template <typename T>
T parseNumber(const std::string& text, const std::string& what, const std::string& key) {
  T value{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    throw Error(what + ": " + key + " value \"" + text + "\" is not a number");
  return value;
}

void expectWords(const std::map<std::string, std::vector<std::string>>& header,
                 const std::string& key, const std::vector<std::string>& want,
                 const std::string& what) {
  if (header.at(key) != want) {
    std::string expected;
    for (const std::string& w : want) expected += " " + w;
    throw Error(what + ": " + key + " must be" + expected + " (only our own layout is read)");
  }
}

}  // namespace

void writeOrganizedPcd(const std::filesystem::path& path, const DepthPatch& patch) {
  const Pose& pose = patch.pose();
  Eigen::Quaterniond q(pose.rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // the same rotation; w >= 0 makes the text canonical
  const int width = patch.width(), height = patch.height();
  std::string header = "# .PCD v0.7 - Point Cloud Data file format\n";
  header += "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  header += "WIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\n";
  header += "VIEWPOINT " + number(pose.translation.x()) + " " + number(pose.translation.y()) + " " +
            number(pose.translation.z()) + " " + number(q.w()) + " " + number(q.x()) + " " +
            number(q.y()) + " " + number(q.z()) + "\n";
  header += "POINTS " + std::to_string(patch.depth().size()) + "\nDATA binary\n";

  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> points(3 * patch.depth().size());
  std::size_t i = 0;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3f p =
          patch.valid(u, v) ? patch.point(u, v) : Eigen::Vector3f(kNaN, kNaN, kNaN);
      for (int k = 0; k < 3; ++k) points[i++] = p[k];
    }
  const std::span<const std::uint8_t> parts[] = {
      {reinterpret_cast<const std::uint8_t*>(header.data()), header.size()},
      {reinterpret_cast<const std::uint8_t*>(points.data()), points.size() * sizeof(float)}};
  writeFileAtomically(path, parts);
}

OrganizedPcd readOrganizedPcd(const std::filesystem::path& path) {
  const std::string what = "PCD file " + path.string();
  const std::string bytes = readFile(path);

  // Header lines up to and including DATA; '#' lines are comments.
  std::map<std::string, std::vector<std::string>> header;
  std::size_t offset = 0;
  while (!header.contains("DATA")) {
    const std::size_t end = bytes.find('\n', offset);
    if (end == std::string::npos) throw Error(what + ": the header has no DATA line");
    std::istringstream words(bytes.substr(offset, end - offset));
    offset = end + 1;
    std::string key;
    if (!(words >> key) || key.starts_with('#')) continue;
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    if (!header.emplace(key, values).second) throw Error(what + ": " + key + " appears twice");
  }
  for (const char* key :
       {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS"})
    if (!header.contains(key)) throw Error(what + ": the header has no " + key + " line");
  expectWords(header, "VERSION", {"0.7"}, what);
  expectWords(header, "FIELDS", {"x", "y", "z"}, what);
  expectWords(header, "SIZE", {"4", "4", "4"}, what);
  expectWords(header, "TYPE", {"F", "F", "F"}, what);
  expectWords(header, "COUNT", {"1", "1", "1"}, what);
  expectWords(header, "DATA", {"binary"}, what);
  for (const char* key : {"WIDTH", "HEIGHT", "POINTS"})
    if (header.at(key).size() != 1) throw Error(what + ": " + key + " needs one value");
  const int width = parseNumber<int>(header.at("WIDTH")[0], what, "WIDTH");
  const int height = parseNumber<int>(header.at("HEIGHT")[0], what, "HEIGHT");
  const auto points = parseNumber<std::uint64_t>(header.at("POINTS")[0], what, "POINTS");
  if (width <= 0 || height <= 0) throw Error(what + ": WIDTH and HEIGHT must be positive");
  if (points != std::uint64_t(width) * std::uint64_t(height))
    throw Error(what + ": POINTS " + std::to_string(points) + " is not WIDTH * HEIGHT");
  // Checked before allocating, so a corrupt header cannot ask for a huge grid.
  constexpr std::size_t kPointBytes = sizeof(std::array<float, 3>);
  static_assert(kPointBytes == 12, "x y z float32, unpadded");
  const std::size_t data_bytes = bytes.size() - offset;
  if (data_bytes % kPointBytes != 0 || data_bytes / kPointBytes != points)
    throw Error(what + ": " + std::to_string(data_bytes) + " bytes of data for " +
                std::to_string(points) + " points of 12 bytes (truncated?)");

  const std::vector<std::string>& vp = header.at("VIEWPOINT");
  if (vp.size() != 7) throw Error(what + ": VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)");
  double x[7];
  for (int i = 0; i < 7; ++i) x[i] = parseNumber<double>(vp[i], what, "VIEWPOINT");
  Eigen::Quaterniond q(x[3], x[4], x[5], x[6]);
  if (!(std::abs(q.norm() - 1.0) < 1e-6) || !Eigen::Vector3d(x[0], x[1], x[2]).allFinite())
    throw Error(what + ": VIEWPOINT is not a pose (translation, unit quaternion)");

  OrganizedPcd cloud{Grid<std::array<float, 3>>(width, height), {}};
  std::memcpy(cloud.points.data(), bytes.data() + offset, data_bytes);
  cloud.viewpoint.rotation = q.normalized().toRotationMatrix();
  cloud.viewpoint.translation = {x[0], x[1], x[2]};
  return cloud;
}

}  // namespace gridscan

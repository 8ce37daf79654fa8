#include "pipeline/io/png_depth.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/png_image.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

constexpr double kUnitsMm[] = {0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0};
constexpr double kMaxValue = 65535;
constexpr const char* kDepthMeaning = "z in the camera frame; 0 = no point";

std::string mm(double value) {
  std::ostringstream text;
  text << value << " mm";
  return text.str();
}

std::string pixelName(int u, int v) {
  return "pixel (" + std::to_string(u) + ", " + std::to_string(v) + ")";
}

// The largest depth; every depth must be positive and finite, as 0 means no point.
double largestDepth(const DepthPatch& patch, const std::string& what) {
  double largest = 0;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      const float d = patch.depth()(u, v);
      if (std::isnan(d)) continue;
      if (!(d > 0) || std::isinf(d))
        throw Error(what + ": " + pixelName(u, v) + " has depth " + mm(d) +
                    "; a PNG depth must be positive and finite");
      largest = std::max(largest, double(d));
    }
  return largest;
}

double chooseUnit(double largest, double unit_mm, const std::string& what) {
  if (unit_mm == 0) {
    for (const double unit : kUnitsMm)
      if (std::round(largest / unit) <= kMaxValue) return unit;
    throw Error(what + ": the largest depth " + mm(largest) +
                " exceeds the 16-bit range at a unit of 1 mm");
  }
  if (!(unit_mm > 0) || std::isinf(unit_mm))
    throw Error(what + ": the unit " + mm(unit_mm) + " must be positive (or 0 for automatic)");
  if (std::round(largest / unit_mm) > kMaxValue)
    throw Error(what + ": the largest depth " + mm(largest) + " needs a unit of at least " +
                mm(largest / kMaxValue) + "; the unit " + mm(unit_mm) + " is too small");
  return unit_mm;
}

std::string cameraJson(const DepthPatch& patch, double unit_mm) {
  const CameraIntrinsics& c = patch.camera().intrinsics();
  const Distortion& d = c.distortion;
  const Eigen::Matrix4d pose = patch.pose().matrix();
  nlohmann::ordered_json j;
  j["width"] = c.width;
  j["height"] = c.height;
  j["K"] = nlohmann::ordered_json::array({c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0});
  j["D"] = nlohmann::ordered_json::array({d.k1, d.k2, d.p1, d.p2, d.k3});
  j["distortion_model"] = "plumb_bob";
  j["depth_unit_mm"] = unit_mm;
  j["open3d_depth_scale"] = 1000.0 / unit_mm;
  j["depth"] = kDepthMeaning;
  nlohmann::ordered_json m = nlohmann::ordered_json::array();
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) m.push_back(pose(r, k));
  j["pose_camera_to_world"] = m;
  return j.dump(2) + "\n";
}

// ---- reading ----

double numberAt(const nlohmann::json& j, const char* key, const std::string& what) {
  if (!j.contains(key) || !j[key].is_number())
    throw Error(what + ": \"" + key + "\" must be a number");
  return j[key].get<double>();
}

int sizeAt(const nlohmann::json& j, const char* key, const std::string& what) {
  if (!j.contains(key) || !j[key].is_number_integer() || j[key].get<std::int64_t>() <= 0 ||
      j[key].get<std::int64_t>() > std::numeric_limits<int>::max())
    throw Error(what + ": \"" + key + "\" must be a positive integer");
  return j[key].get<int>();
}

std::vector<double> numbersAt(const nlohmann::json& j, const char* key, std::size_t count,
                              const std::string& what) {
  const std::string wrong =
      what + ": \"" + key + "\" must be an array of " + std::to_string(count) + " numbers";
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != count) throw Error(wrong);
  std::vector<double> values;
  for (const nlohmann::json& x : j[key]) {
    if (!x.is_number()) throw Error(wrong);
    values.push_back(x.get<double>());
  }
  return values;
}

struct CameraFile {
  CameraIntrinsics intrinsics;
  double unit_mm = 0;
  Pose camera_to_world;
};

CameraFile readCameraJson(const fs::path& path) {
  const std::string what = "PNG depth camera file " + path.string();
  std::ifstream in(path);
  if (!in) throw Error(what + ": cannot open it (it must lie beside the PNG)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(what + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw Error(what + ": not a JSON object");

  CameraFile camera;
  CameraIntrinsics& c = camera.intrinsics;
  c.width = sizeAt(j, "width", what);
  c.height = sizeAt(j, "height", what);
  const std::vector<double> k = numbersAt(j, "K", 9, what);
  if (k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
    throw Error(what + ": \"K\" must be [fx, 0, cx, 0, fy, cy, 0, 0, 1]");
  c.fx = k[0];
  c.cx = k[2];
  c.fy = k[4];
  c.cy = k[5];
  if (!j.contains("distortion_model") || j["distortion_model"] != "plumb_bob")
    throw Error(what + ": \"distortion_model\" must be \"plumb_bob\"");
  const std::vector<double> d = numbersAt(j, "D", 5, what);
  c.distortion = {d[0], d[1], d[2], d[3], d[4]};
  c.validate(what);

  camera.unit_mm = numberAt(j, "depth_unit_mm", what);
  if (!(camera.unit_mm > 0) || std::isinf(camera.unit_mm))
    throw Error(what + ": \"depth_unit_mm\" must be positive");
  const std::vector<double> m = numbersAt(j, "pose_camera_to_world", 16, what);
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) camera.camera_to_world.rotation(r, col) = m[4 * r + col];
    camera.camera_to_world.translation[r] = m[4 * r + 3];
  }
  if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1 || !camera.camera_to_world.isRigid())
    throw Error(what + ": \"pose_camera_to_world\" is not a rigid transform");
  return camera;
}

}  // namespace

std::filesystem::path pngDepthCameraPath(const std::filesystem::path& png) {
  return png.parent_path() / (png.stem().string() + ".camera.json");
}

void writePngDepth(const std::filesystem::path& png, const DepthPatch& patch, double unit_mm) {
  const std::string what = "PNG depth export " + png.string();
  const double unit = chooseUnit(largestDepth(patch, what), unit_mm, what);

  Grid<std::uint16_t> values(patch.width(), patch.height());
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      const float d = patch.depth()(u, v);
      const double value = std::isnan(d) ? 0 : std::round(d / unit);
      if (!std::isnan(d) && value == 0)
        throw Error(what + ": " + pixelName(u, v) + " has depth " + mm(d) +
                    ", which would read as no point at the unit " + mm(unit));
      values(u, v) = std::uint16_t(value);
    }
  // Both files are staged before either is renamed, so a failure leaves the earlier pair.
  const std::vector<std::uint8_t> encoded = encodePng(values, what);
  StagedFile camera(pngDepthCameraPath(png), cameraJson(patch, unit));
  StagedFile image(png, encoded);
  camera.commit();
  image.commit();
}

PngDepth readPngDepth(const std::filesystem::path& png) {
  const std::string what = "PNG depth " + png.string();
  std::error_code ec;
  if (!fs::is_regular_file(png, ec)) throw Error(what + ": no such file");
  const CameraFile camera = readCameraJson(pngDepthCameraPath(png));

  const std::string bytes = readFile(png);
  const std::span<const std::uint8_t> data = asBytes(bytes);
  // The size is checked before anything is decoded.
  const PngHeader header = readPngHeader(data, what);
  const auto width = std::uint32_t(camera.intrinsics.width);
  const auto height = std::uint32_t(camera.intrinsics.height);
  if (header.width != width || header.height != height)
    throw Error(what + ": the image is " + std::to_string(header.width) + "x" +
                std::to_string(header.height) + " but its camera file says " +
                std::to_string(width) + "x" + std::to_string(height));
  const Image16 image = decodePng16(data, what);

  PngDepth out{Grid<float>(image.width(), image.height()), camera.unit_mm, camera.intrinsics,
               camera.camera_to_world};
  for (std::size_t i = 0; i < image.size(); ++i)
    out.depth_mm[i] = image[i] == 0 ? std::numeric_limits<float>::quiet_NaN()
                                    : float(double(image[i]) * camera.unit_mm);
  return out;
}

}  // namespace gridscan

#include "pipeline/io/model_json.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <set>

#include "pipeline/core/camera_model.h"
#include "pipeline/core/error.h"

namespace gridscan {
namespace {

constexpr int kMaxJsonDepth = 16;

// CameraIntrinsics::validate walks about 1300 points of the image; every patch of a camera carries
// the same intrinsics, so the last few that passed are remembered (validation is a pure function).
void validateIntrinsics(const CameraIntrinsics& intrinsics, const std::string& what) {
  static std::mutex mutex;
  static std::deque<CameraIntrinsics> passed;
  {
    std::lock_guard lock(mutex);
    if (std::find(passed.begin(), passed.end(), intrinsics) != passed.end()) return;
  }
  intrinsics.validate(what);
  std::lock_guard lock(mutex);
  if (passed.size() == 8) passed.pop_front();
  passed.push_back(intrinsics);
}

// A value as it appears in the document, short enough for a message.
std::string describe(const Json& value) {
  if (value.is_structured()) return std::string("an ") + value.type_name();
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

}  // namespace

Json parseJson(std::string_view text, std::string_view what) {
  const std::string name(what);
  // A raw NUL is never valid JSON, but nlohmann stops at one and accepts what came before.
  if (text.find('\0') != std::string_view::npos) throw Error(name + ": JSON text holds a NUL byte");
  std::vector<std::set<std::string>> keys;  // the keys seen in each open object
  const Json::parser_callback_t check = [&](int depth, Json::parse_event_t event, Json& parsed) {
    if (depth > kMaxJsonDepth)
      throw Error(name + ": JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    if (event == Json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (event == Json::parse_event_t::object_end) {
      keys.pop_back();
    } else if (event == Json::parse_event_t::key) {
      const std::string& key = parsed.get_ref<const std::string&>();
      if (!keys.back().insert(key).second)
        throw Error(name + ": field \"" + key + "\" appears twice in one object");
    }
    return true;
  };
  try {
    return Json::parse(text, check);
  } catch (const Json::exception& e) {
    throw Error(name + ": not valid JSON: " + e.what());
  }
}

JsonFields::JsonFields(const Json& object, std::string what, std::string path)
    : object_(object), what_(std::move(what)), path_(std::move(path)) {
  if (!object_.is_object())
    throw Error(what_ + ": " + (path_.empty() ? "the document" : "field \"" + path_ + "\"") +
                ": expected an object, got " + describe(object_));
}

std::string JsonFields::path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

int JsonFields::formatVersion(std::string_view format, int min_version, int max_version) {
  if (const std::string got = string("format"); got != format)
    fail("format", "expected \"" + std::string(format) + "\", got \"" + got + "\"");
  const std::int64_t version = integer("version", 0, INT32_MAX);
  if (version < min_version || version > max_version) {
    const std::string reads = min_version == max_version ? std::to_string(max_version)
                                                         : std::to_string(min_version) + ".." +
                                                               std::to_string(max_version);
    fail("version", "version " + std::to_string(version) + " is not supported (this build reads " +
                        reads + ")");
  }
  return int(version);
}

void JsonFields::fail(std::string_view key, const std::string& problem) const {
  throw Error(what_ + ": field \"" + path(key) + "\": " + problem);
}

const Json& JsonFields::get(std::string_view key) {
  const auto found = object_.find(key);
  if (found == object_.end()) fail(key, "missing");
  read_.emplace_back(key);
  return *found;
}

double JsonFields::number(std::string_view key) {
  const Json& value = get(key);
  if (!value.is_number()) fail(key, "expected a number, got " + describe(value));
  const double number = value.get<double>();
  if (!std::isfinite(number)) fail(key, "expected a finite number, got " + describe(value));
  return number;
}

std::int64_t JsonFields::integer(std::string_view key, std::int64_t min, std::int64_t max) {
  const Json& value = get(key);
  const std::string range = std::to_string(min) + ".." + std::to_string(max);
  bool ok = false;
  std::int64_t result = 0;
  if (value.is_number_unsigned()) {
    const std::uint64_t u = value.get<std::uint64_t>();
    ok = u <= std::uint64_t(std::numeric_limits<std::int64_t>::max());
    result = std::int64_t(u);
  } else if (value.is_number_integer()) {
    ok = true;
    result = value.get<std::int64_t>();
  }
  if (!ok || result < min || result > max)
    fail(key, "expected an integer in " + range + ", got " + describe(value));
  return result;
}

std::uint64_t JsonFields::unsignedInteger(std::string_view key) {
  const Json& value = get(key);
  if (!value.is_number_unsigned())
    fail(key, "expected a non-negative integer, got " + describe(value));
  return value.get<std::uint64_t>();
}

std::string JsonFields::string(std::string_view key) {
  const Json& value = get(key);
  if (!value.is_string()) fail(key, "expected a string, got " + describe(value));
  return value.get<std::string>();
}

std::vector<double> JsonFields::numbers(std::string_view key, std::size_t count) {
  const Json& value = get(key);
  const std::string want = "expected an array of " + std::to_string(count) + " finite numbers";
  if (!value.is_array()) fail(key, want + ", got " + describe(value));
  if (value.size() != count)
    fail(key, want + ", got " + std::to_string(value.size()) + " elements");
  std::vector<double> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const Json& element = value[i];
    if (!element.is_number() || !std::isfinite(element.get<double>()))
      fail(key, want + ", element " + std::to_string(i) + " is " + describe(element));
    out.push_back(element.get<double>());
  }
  return out;
}

JsonFields JsonFields::object(std::string_view key) {
  return {get(key), what_, path(key)};
}

const Json& JsonFields::array(std::string_view key) {
  const Json& value = get(key);
  if (!value.is_array()) fail(key, "expected an array, got " + describe(value));
  return value;
}

void JsonFields::finish() const {
  for (const auto& [key, value] : object_.items())
    if (std::find(read_.begin(), read_.end(), key) == read_.end())
      fail(key, "unknown field (a typo?)");
}

Json toJson(const CameraIntrinsics& c) {
  const Distortion& d = c.distortion;
  return {{"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"distortion", {d.k1, d.k2, d.p1, d.p2, d.k3}}};
}

Json toJson(const Pose& pose) {
  const Eigen::Matrix3d& r = pose.rotation;
  const Eigen::Vector3d& t = pose.translation;
  return {{"rotation",
           {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)}},
          {"translation", {t.x(), t.y(), t.z()}}};
}

Json toJson(const RigModel& rig) {
  if (!rig.camera) throw Error("rig model: the rig has no camera model");
  return {{"camera", toJson(rig.camera->intrinsics())},
          {"projector", toJson(rig.projector.intrinsics)},
          {"camera_to_projector", toJson(rig.camera_to_projector)}};
}

Json toJson(const PatchMetadata& m) {
  return {{"patch_id", m.patch_id},         {"scan_id", m.scan_id},         {"view", m.view},
          {"timestamp_ns", m.timestamp_ns}, {"exposure_us", m.exposure_us}, {"pattern", m.pattern}};
}

CameraIntrinsics intrinsicsFromJson(JsonFields f) {
  CameraIntrinsics c;
  c.width = int(f.integer("width", 1, 32768));
  c.height = int(f.integer("height", 1, 32768));
  c.fx = f.number("fx");
  c.fy = f.number("fy");
  c.cx = f.number("cx");
  c.cy = f.number("cy");
  const std::vector<double> d = f.numbers("distortion", 5);
  c.distortion = {d[0], d[1], d[2], d[3], d[4]};
  f.finish();
  validateIntrinsics(c, f.objectPath().empty() ? f.what() : f.what() + ": " + f.objectPath());
  return c;
}

Pose poseFromJson(JsonFields f) {
  const std::vector<double> r = f.numbers("rotation", 9);
  const std::vector<double> t = f.numbers("translation", 3);
  f.finish();
  Pose pose;
  pose.rotation << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  pose.translation = {t[0], t[1], t[2]};
  if (!pose.isRigid())
    f.fail("rotation", "not a rotation matrix (must be orthonormal with determinant +1, to 1e-6)");
  return pose;
}

RigModel rigFromJson(JsonFields f) {
  const CameraIntrinsics camera = intrinsicsFromJson(f.object("camera"));
  RigModel rig;
  rig.projector.intrinsics = intrinsicsFromJson(f.object("projector"));
  rig.camera_to_projector = poseFromJson(f.object("camera_to_projector"));
  f.finish();
  // The ray table is built only once the whole document has passed.
  rig.camera = CameraModel::shared(camera);
  rig.validate(f.what());
  return rig;
}

namespace {

Json toJson(const IntrinsicsSigma& s) {
  const Distortion& d = s.distortion;
  return {{"fx", s.fx},
          {"fy", s.fy},
          {"cx", s.cx},
          {"cy", s.cy},
          {"distortion", {d.k1, d.k2, d.p1, d.p2, d.k3}}};
}

double sigma(JsonFields& f, std::string_view key) {
  const double value = f.number(key);
  if (value < 0) f.fail(key, "a standard deviation must not be negative, got " + describe(value));
  return value;
}

std::vector<double> sigmas(JsonFields& f, std::string_view key, std::size_t count) {
  std::vector<double> values = f.numbers(key, count);
  for (std::size_t i = 0; i < count; ++i)
    if (values[i] < 0)
      f.fail(key, "a standard deviation must not be negative, element " + std::to_string(i) +
                      " is " + describe(values[i]));
  return values;
}

IntrinsicsSigma intrinsicsSigmaFromJson(JsonFields f) {
  IntrinsicsSigma s;
  s.fx = sigma(f, "fx");
  s.fy = sigma(f, "fy");
  s.cx = sigma(f, "cx");
  s.cy = sigma(f, "cy");
  const std::vector<double> d = sigmas(f, "distortion", 5);
  s.distortion = {d[0], d[1], d[2], d[3], d[4]};
  f.finish();
  return s;
}

}  // namespace

Json toJson(const RigUncertainty& u) {
  const auto vector = [](const Eigen::Vector3d& v) { return Json{v.x(), v.y(), v.z()}; };
  return {
      {"camera", toJson(u.camera)},
      {"projector", toJson(u.projector)},
      {"camera_to_projector",
       {{"rotation_rad", vector(u.rotation_rad)}, {"translation_mm", vector(u.translation_mm)}}},
      {"baseline_mm", u.baseline_mm},
      {"camera_rms_px", u.camera_rms_px},
      {"projector_rms_px", u.projector_rms_px},
      {"views", u.views},
      {"corners", u.corners},
      {"working_distance_mm", u.working_distance_mm},
      {"camera_projection_px", u.camera_projection_px},
      {"projector_projection_px", u.projector_projection_px},
      {"depth_mm", u.depth_mm}};
}

RigUncertainty uncertaintyFromJson(JsonFields f) {
  RigUncertainty u;
  u.camera = intrinsicsSigmaFromJson(f.object("camera"));
  u.projector = intrinsicsSigmaFromJson(f.object("projector"));
  JsonFields extrinsics = f.object("camera_to_projector");
  const std::vector<double> r = sigmas(extrinsics, "rotation_rad", 3);
  const std::vector<double> t = sigmas(extrinsics, "translation_mm", 3);
  extrinsics.finish();
  u.rotation_rad = {r[0], r[1], r[2]};
  u.translation_mm = {t[0], t[1], t[2]};
  u.baseline_mm = sigma(f, "baseline_mm");
  u.camera_rms_px = sigma(f, "camera_rms_px");
  u.projector_rms_px = sigma(f, "projector_rms_px");
  u.views = int(f.integer("views", 0, INT32_MAX));
  u.corners = int(f.integer("corners", 0, INT32_MAX));
  u.working_distance_mm = sigma(f, "working_distance_mm");
  u.camera_projection_px = sigma(f, "camera_projection_px");
  u.projector_projection_px = sigma(f, "projector_projection_px");
  u.depth_mm = sigma(f, "depth_mm");
  f.finish();
  return u;
}

PatchMetadata metadataFromJson(JsonFields f) {
  PatchMetadata m;
  m.patch_id = f.unsignedInteger("patch_id");
  m.scan_id = f.unsignedInteger("scan_id");
  m.view = std::uint32_t(f.integer("view", 0, std::numeric_limits<std::uint32_t>::max()));
  m.timestamp_ns = f.integer("timestamp_ns", std::numeric_limits<std::int64_t>::min(),
                             std::numeric_limits<std::int64_t>::max());
  m.exposure_us = f.number("exposure_us");
  m.pattern = f.string("pattern");
  f.finish();
  return m;
}

}  // namespace gridscan

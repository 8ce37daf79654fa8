// JSON forms of the model types, shared by the .gsp header and the calibration files, and a strict
// reader for JSON objects. Internal to pipeline/io: public headers do not include this one.
//
//   CameraIntrinsics  {"width", "height", "fx", "fy", "cx", "cy", "distortion": [k1, k2, p1, p2,
//   k3]} Pose              {"rotation": [9 numbers, row-major], "translation": [x, y, z] (mm)}
//   RigModel          {"camera": {intrinsics}, "projector": {intrinsics}, "camera_to_projector":
//   {pose}} PatchMetadata     {"patch_id", "scan_id", "view", "timestamp_ns", "exposure_us",
//   "pattern"}
//
// Every field is required and no other field is accepted, so a typo is an error, not a default.
// Errors are gridscan::Error and read "<what>: field "<path>": <problem>", e.g.
//   cam.json: field "distortion": expected an array of 5 numbers, got 4 elements
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/depth_patch.h"
#include "pipeline/core/pose.h"
#include "pipeline/core/rig_model.h"

namespace gridscan {

// Objects keep their keys in insertion order, so written files read in a sensible order.
using Json = nlohmann::ordered_json;

// Parses JSON text. Rejects (gridscan::Error naming `what`) invalid JSON, a NUL byte, a key
// repeated within one object (nlohmann would keep the last silently), and nesting deeper than 16
// levels.
Json parseJson(std::string_view text, std::string_view what);

// Reads the fields of one JSON object, each at most once, and names the field in every error.
// finish() rejects the fields that were never read.
class JsonFields {
 public:
  // `path` is the object's place in the document ("" for the root, else e.g. "camera" or
  // "channels[1]"). Throws when `object` is not an object.
  JsonFields(const Json& object, std::string what, std::string path);

  // The field's value; throws when it is missing.
  const Json& get(std::string_view key);
  double number(std::string_view key);  // finite
  std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max);
  std::uint64_t unsignedInteger(std::string_view key);
  std::string string(std::string_view key);
  std::vector<double> numbers(std::string_view key, std::size_t count);  // finite
  JsonFields object(std::string_view key);
  const Json& array(std::string_view key);
  // A file's "format", which must be `format`, then its "version", which must lie in
  // min_version..max_version; returns the version. Read first, so that another kind of file or a
  // newer version gets that error and no other.
  int formatVersion(std::string_view format, int min_version, int max_version);

  // Throws naming the first field that was never read.
  void finish() const;

  // `key`'s full path, for messages, e.g. camera.fx.
  std::string path(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, const std::string& problem) const;
  const std::string& what() const { return what_; }
  const std::string& objectPath() const { return path_; }

 private:
  const Json& object_;
  std::string what_;
  std::string path_;
  std::vector<std::string> read_;
};

Json toJson(const CameraIntrinsics& intrinsics);
Json toJson(const Pose& pose);
Json toJson(const RigModel& rig);  // throws when the rig has no camera
Json toJson(const PatchMetadata& metadata);
// The standard deviations of a calibration (RigUncertainty), every one a number >= 0:
//   {"camera": {"fx", "fy", "cx", "cy", "distortion": [5]}, "projector": {...},
//    "camera_to_projector": {"rotation_rad": [3], "translation_mm": [3]}, "baseline_mm",
//    "camera_rms_px", "projector_rms_px", "views", "corners", "working_distance_mm",
//    "camera_projection_px", "projector_projection_px", "depth_mm"}
Json toJson(const RigUncertainty& uncertainty);
RigUncertainty uncertaintyFromJson(JsonFields fields);

// Each reads every field of the object and then finish()es it. Intrinsics are validated
// (CameraIntrinsics::validate), poses must be rigid (Pose::isRigid), rigs pass RigModel::validate;
// the rig's camera comes from CameraModel::shared.
CameraIntrinsics intrinsicsFromJson(JsonFields fields);
Pose poseFromJson(JsonFields fields);
RigModel rigFromJson(JsonFields fields);
PatchMetadata metadataFromJson(JsonFields fields);

}  // namespace gridscan

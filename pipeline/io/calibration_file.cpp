#include "pipeline/io/calibration_file.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/model_json.h"

namespace gridscan {
namespace {

// Camera files are at version 1. Rig files: version 1 has no uncertainty, version 2 (what a
// calibration writes) requires one.
constexpr int kVersion = 1;
constexpr int kRigVersion = 2;

// Reads the file, checks its "format" and "version" (1..max_version), and hands the version and
// the rest of the root object to `parse`.
template <typename Parse>
auto load(const std::filesystem::path& path, std::string_view format, int max_version,
          Parse parse) {
  const std::string what = path.string();
  const Json document =
      parseJson(readFile(path, kCalibrationFileMaxBytes, "a calibration file"), what);
  JsonFields root(document, what, "");
  const int version = root.formatVersion(format, 1, max_version);
  return parse(version, std::move(root));
}

void save(const std::filesystem::path& path, std::string_view format, int version, Json body) {
  Json document = {{"format", format}, {"version", version}};
  document.update(body);
  writeFileAtomically(path, document.dump(2) + "\n");
}

}  // namespace

std::shared_ptr<const CameraModel> loadCamera(const std::filesystem::path& path) {
  return CameraModel::shared(load(path, "gridscan-camera", kVersion, [](int, JsonFields root) {
    return intrinsicsFromJson(std::move(root));
  }));
}

void saveCamera(const std::filesystem::path& path, const CameraIntrinsics& intrinsics) {
  intrinsics.validate(path.string());
  save(path, "gridscan-camera", kVersion, toJson(intrinsics));
}

RigModel loadRig(const std::filesystem::path& path) {
  return load(path, "gridscan-rig", kRigVersion, [](int version, JsonFields root) {
    // Read first, so that rigFromJson's check for unknown fields passes it.
    std::optional<RigUncertainty> uncertainty;
    if (version >= 2) uncertainty = uncertaintyFromJson(root.object("uncertainty"));
    RigModel rig = rigFromJson(std::move(root));
    rig.uncertainty = uncertainty;
    return rig;
  });
}

void saveRig(const std::filesystem::path& path, const RigModel& rig) {
  rig.validate(path.string());
  Json body = toJson(rig);
  if (rig.uncertainty) body["uncertainty"] = toJson(*rig.uncertainty);
  save(path, "gridscan-rig", rig.uncertainty ? kRigVersion : 1, std::move(body));
}

}  // namespace gridscan

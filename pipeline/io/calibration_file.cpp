#include "pipeline/io/calibration_file.h"

#include <cstdint>
#include <string>
#include <string_view>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/model_json.h"

namespace gridscan {
namespace {

constexpr int kVersion = 1;

// Reads the file, checks its "format" and "version", and hands the rest of the root object to
// `parse`.
template <typename Parse>
auto load(const std::filesystem::path& path, std::string_view format, Parse parse) {
  const std::string what = path.string();
  const Json document =
      parseJson(readFile(path, kCalibrationFileMaxBytes, "a calibration file"), what);
  JsonFields root(document, what, "");
  if (const std::string got = root.string("format"); got != format)
    root.fail("format", "expected \"" + std::string(format) + "\", got \"" + got + "\"");
  if (const std::int64_t got = root.integer("version", 0, INT32_MAX); got != kVersion)
    root.fail("version", "version " + std::to_string(got) + " is not supported (this build reads " +
                             std::to_string(kVersion) + ")");
  return parse(std::move(root));
}

void save(const std::filesystem::path& path, std::string_view format, Json body) {
  Json document = {{"format", format}, {"version", kVersion}};
  document.update(body);
  writeFileAtomically(path, document.dump(2) + "\n");
}

}  // namespace

std::shared_ptr<const CameraModel> loadCamera(const std::filesystem::path& path) {
  return CameraModel::shared(load(path, "gridscan-camera", intrinsicsFromJson));
}

void saveCamera(const std::filesystem::path& path, const CameraIntrinsics& intrinsics) {
  intrinsics.validate(path.string());
  save(path, "gridscan-camera", toJson(intrinsics));
}

RigModel loadRig(const std::filesystem::path& path) {
  return load(path, "gridscan-rig", rigFromJson);
}

void saveRig(const std::filesystem::path& path, const RigModel& rig) {
  rig.validate(path.string());
  save(path, "gridscan-rig", toJson(rig));
}

}  // namespace gridscan

// Calibration files: round trips, and a clear error naming the file and the field for each kind of
// bad file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/io/calibration_file.h"
#include "sim/default_rig.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

CameraIntrinsics projectorIntrinsics() {
  CameraIntrinsics p;
  p.width = 1280;
  p.height = 800;
  p.fx = p.fy = 1500.0 / 0.9;
  p.cx = 640.25;
  p.cy = 799.5;  // a projector's principal point sits near its bottom edge
  p.distortion = {0.02, -0.01, 0, 0, 0};
  return p;
}

RigModel defaultRig() {
  RigModel rig;
  rig.camera = CameraModel::shared(sim::defaultCameraIntrinsics());
  rig.projector.intrinsics = projectorIntrinsics();
  rig.camera_to_projector = Pose::fromAxisAngle({0.01, -0.35, 0.002}, {-150.125, 1.5, 20.0 / 3});
  return rig;
}

class CalibrationFile : public ::testing::Test {
 protected:
  // Keeps the default camera's model (and its ray table) alive, so each load does not rebuild it.
  static void SetUpTestSuite() { camera_ = CameraModel::shared(sim::defaultCameraIntrinsics()); }
  static void TearDownTestSuite() { camera_.reset(); }

  void SetUp() override { dir = testing::freshTestDir(); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path path = dir / name;
    std::ofstream(path) << text;
    return path;
  }

  // A camera (or rig) file with `edit` applied to its JSON.
  fs::path editedCamera(const std::string& name, const std::function<void(ordered_json&)>& edit) {
    saveCamera(dir / name, sim::defaultCameraIntrinsics());
    std::ifstream in(dir / name);
    ordered_json json = ordered_json::parse(in);
    edit(json);
    return write(name, json.dump(2));
  }
  fs::path editedRig(const std::string& name, const std::function<void(ordered_json&)>& edit) {
    saveRig(dir / name, defaultRig());
    std::ifstream in(dir / name);
    ordered_json json = ordered_json::parse(in);
    edit(json);
    return write(name, json.dump(2));
  }

  static std::string errorOf(const std::function<void()>& load) {
    try {
      load();
    } catch (const Error& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "threw a non-gridscan exception: " << e.what();
      return "";
    }
    ADD_FAILURE() << "did not throw";
    return "";
  }
  static std::string cameraError(const fs::path& path) {
    return errorOf([&] { loadCamera(path); });
  }
  static std::string rigError(const fs::path& path) {
    return errorOf([&] { loadRig(path); });
  }

  fs::path dir;
  static std::shared_ptr<const CameraModel> camera_;
};

std::shared_ptr<const CameraModel> CalibrationFile::camera_;

TEST_F(CalibrationFile, CameraRoundTripsExactlyAndSharesTheModel) {
  const CameraIntrinsics intrinsics = sim::defaultCameraIntrinsics();
  saveCamera(dir / "camera.json", intrinsics);
  const auto camera = loadCamera(dir / "camera.json");
  EXPECT_EQ(camera->intrinsics(), intrinsics);
  EXPECT_EQ(camera.get(), CameraModel::shared(intrinsics).get());

  std::ifstream in(dir / "camera.json");
  const ordered_json json = ordered_json::parse(in);
  EXPECT_EQ(json.begin().key(), "format");  // written in a readable order
  EXPECT_EQ(json["format"], "gridscan-camera");
  EXPECT_EQ(json["version"], 1);
}

TEST_F(CalibrationFile, RigRoundTripsExactly) {
  const RigModel rig = defaultRig();
  saveRig(dir / "rig.json", rig);
  const RigModel loaded = loadRig(dir / "rig.json");
  EXPECT_EQ(loaded.camera.get(), rig.camera.get());
  EXPECT_EQ(loaded.projector.intrinsics, rig.projector.intrinsics);
  EXPECT_EQ(loaded.camera_to_projector.rotation, rig.camera_to_projector.rotation);
  EXPECT_EQ(loaded.camera_to_projector.translation, rig.camera_to_projector.translation);

  saveRig(dir / "rig.json", loaded);  // overwriting leaves no temporary file
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename(), "rig.json");
}

TEST_F(CalibrationFile, MissingWrongTypeAndWrongLengthFieldsAreNamed) {
  const std::string missing =
      cameraError(editedCamera("missing.json", [](auto& j) { j.erase("fy"); }));
  EXPECT_CONTAINS(missing, "missing.json");
  EXPECT_CONTAINS(missing, "\"fy\"");
  EXPECT_CONTAINS(missing, "missing");

  const std::string type =
      cameraError(editedCamera("type.json", [](auto& j) { j["fx"] = "3333"; }));
  EXPECT_CONTAINS(type, "type.json");
  EXPECT_CONTAINS(type, "\"fx\"");
  EXPECT_CONTAINS(type, "expected a number");

  const std::string width =
      cameraError(editedCamera("width.json", [](auto& j) { j["width"] = 1280.5; }));
  EXPECT_CONTAINS(width, "width.json");
  EXPECT_CONTAINS(width, "\"width\"");

  const std::string length =
      cameraError(editedCamera("length.json", [](auto& j) { j["distortion"].erase(4); }));
  EXPECT_CONTAINS(length, "length.json");
  EXPECT_CONTAINS(length, "\"distortion\"");
  EXPECT_CONTAINS(length, "got 4 elements");

  const std::string typo = cameraError(editedCamera("typo.json", [](auto& j) { j["k1"] = 0.1; }));
  EXPECT_CONTAINS(typo, "typo.json");
  EXPECT_CONTAINS(typo, "\"k1\"");
  EXPECT_CONTAINS(typo, "unknown field");

  const std::string nested =
      rigError(editedRig("nested.json", [](auto& j) { j["projector"].erase("cx"); }));
  EXPECT_CONTAINS(nested, "nested.json");
  EXPECT_CONTAINS(nested, "\"projector.cx\"");

  const std::string huge = cameraError(write("huge.json", R"({"format": "gridscan-camera",
      "version": 1, "width": 1280, "height": 1024, "fx": 1e999, "fy": 1, "cx": 1, "cy": 1,
      "distortion": [0, 0, 0, 0, 0]})"));
  EXPECT_CONTAINS(huge, "huge.json");
}

TEST_F(CalibrationFile, InvalidModelsAreRejected) {
  const std::string rotation = rigError(
      editedRig("rotation.json", [](auto& j) { j["camera_to_projector"]["rotation"][0] = 1.01; }));
  EXPECT_CONTAINS(rotation, "rotation.json");
  EXPECT_CONTAINS(rotation, "camera_to_projector.rotation");

  const std::string focal = cameraError(editedCamera("focal.json", [](auto& j) { j["fx"] = 0; }));
  EXPECT_CONTAINS(focal, "focal.json");
  EXPECT_CONTAINS(focal, "fx");

  const std::string lens = rigError(editedRig("lens.json", [](auto& j) {
    j["projector"]["distortion"][0] = -5.0;  // folds the image over: not invertible
  }));
  EXPECT_CONTAINS(lens, "lens.json");
  EXPECT_CONTAINS(lens, "projector");
  EXPECT_CONTAINS(lens, "distortion");

  CameraIntrinsics bad = sim::defaultCameraIntrinsics();
  bad.fy = -1;
  EXPECT_CONTAINS(errorOf([&] { saveCamera(dir / "bad.json", bad); }), "bad.json");
  EXPECT_FALSE(fs::exists(dir / "bad.json"));
}

TEST_F(CalibrationFile, WrongFormatOrVersion) {
  const std::string format = cameraError(editedRig("format.json", [](auto&) {}));
  EXPECT_CONTAINS(format, "format.json");
  EXPECT_CONTAINS(format, "gridscan-camera");
  const std::string version =
      rigError(editedRig("version.json", [](auto& j) { j["version"] = 3; }));
  EXPECT_CONTAINS(version, "version.json");
  EXPECT_CONTAINS(version, "version 3");
  const std::string none = rigError(editedRig("none.json", [](auto& j) { j.erase("format"); }));
  EXPECT_CONTAINS(none, "\"format\"");
}

TEST_F(CalibrationFile, UnreadableFilesAreNamed) {
  saveRig(dir / "whole.json", defaultRig());
  std::string text;
  {
    std::ifstream in(dir / "whole.json");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string truncated = rigError(write("truncated.json", text.substr(0, text.size() / 2)));
  EXPECT_CONTAINS(truncated, "truncated.json");
  EXPECT_CONTAINS(truncated, "not valid JSON");

  const std::string twice = cameraError(write("twice.json", R"({"format": "gridscan-camera",
      "version": 1, "version": 1})"));
  EXPECT_CONTAINS(twice, "twice.json");
  EXPECT_CONTAINS(twice, "twice");

  EXPECT_CONTAINS(cameraError(write("empty.json", "")), "empty.json");
  EXPECT_CONTAINS(cameraError(write("array.json", "[]")), "array.json");

  fs::create_directories(dir / "folder.json");
  const std::string folder = cameraError(dir / "folder.json");
  EXPECT_CONTAINS(folder, "folder.json");
  EXPECT_CONTAINS(folder, "directory");

  const std::string missing = rigError(dir / "nowhere.json");
  EXPECT_CONTAINS(missing, "nowhere.json");
  EXPECT_CONTAINS(missing, "No such file");

  const std::string big =
      cameraError(write("big.json", std::string(kCalibrationFileMaxBytes + 1, ' ')));
  EXPECT_CONTAINS(big, "big.json");
  EXPECT_CONTAINS(big, "bytes");

  const std::string unwritable = errorOf(
      [&] { saveCamera(dir / "no" / "such" / "cam.json", sim::defaultCameraIntrinsics()); });
  EXPECT_CONTAINS(unwritable, "cam.json");
  EXPECT_FALSE(fs::exists(dir / "no"));
}

}  // namespace
}  // namespace gridscan

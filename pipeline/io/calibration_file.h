// Calibration files: a camera's intrinsics, or a whole rig, as JSON.
//   {"format": "gridscan-camera", "version": 1, "width": ..., "distortion": [...]}
//   {"format": "gridscan-rig", "version": 1, "camera": {...}, "projector": {...},
//    "camera_to_projector": {"rotation": [...], "translation": [...]}}
//   version 2 of gridscan-rig, what `gridscan calibrate solve` writes, adds the required
//   "uncertainty": {...} (model_json.h, docs/calibration.md); a rig without one is written as 1.
// docs/formats.md is the specification. Loading rejects (gridscan::Error naming the file and the
// field) anything that is not exactly such a file; saving is atomic.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/camera_model.h"
#include "pipeline/core/rig_model.h"

namespace gridscan {

// Larger files are rejected before they are read.
inline constexpr std::size_t kCalibrationFileMaxBytes = 1 << 20;

// The camera through CameraModel::shared, so it shares its ray table with every equal camera.
std::shared_ptr<const CameraModel> loadCamera(const std::filesystem::path& path);
// Validates the intrinsics first, so a file is only written if it would load.
void saveCamera(const std::filesystem::path& path, const CameraIntrinsics& intrinsics);

RigModel loadRig(const std::filesystem::path& path);
// Validates the rig first (RigModel::validate).
void saveRig(const std::filesystem::path& path, const RigModel& rig);

}  // namespace gridscan

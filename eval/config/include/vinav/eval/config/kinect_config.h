// The `kinect:` section of a pipeline file: overrides of the Kinect v1 calibration that `vinav live` registers the
// depth with (sensors/live kinect_calibration.h holds the defaults; this library does not depend on it: the disparity
// coefficients are a DisparityModel of sensors/, checked by its one rule).
//
//   kinect:
//     ir: {width: 640, height: 480, fx: 594.214, fy: 591.040, cx: 339.308, cy: 242.739, distortion: [0, 0, 0, 0, 0]}
//                                 # the IR (depth) camera: a camera file's keys inline, or a path to a camera file
//     T_rgb_ir: {q_xyzw: [qx, qy, qz, qw], p: [x, y, z]}   # or a 4x4 matrix; x_rgb = T_rgb_ir · x_ir, metres
//     disparity_c0: 3.3309495161  # depth z = 1 / (c0 + c1 · raw), 1/m, > 0
//     disparity_c1: -0.0030711016 # 1/m per raw unit, < 0
// Every key is optional (absent: the default calibration's value). The colour camera is the pipeline's `camera`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/disparity_model.h"
#include "vinav/sensors/geometry.h"

namespace vinav {

class ConfigReader;

struct KinectOverrides {
  std::optional<CameraModel> ir;
  std::optional<Pose> T_rgb_ir;
  /// disparity_c0 / disparity_c1, set when either is given (the other keeps DisparityModel's default, which is the
  /// default calibration's).
  std::optional<DisparityModel> disparity;
  /// The given values' rules: the ir camera's and DisparityModel's (the ones KinectCalibration::IsValid applies).
  bool IsValid(std::string* error) const;
};

/// Reads the keys above from the section's map; InputError naming file, line and key for a bad value.
void read_kinect_overrides(ConfigReader& reader, KinectOverrides& out);
/// The `kinect:` section of a pipeline file (all empty when it has none); unknown keys in it are errors.
KinectOverrides load_kinect_overrides(const std::filesystem::path& pipeline_file);

}  // namespace vinav

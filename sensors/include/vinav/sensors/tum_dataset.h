// TUM RGB-D dataset folder: rgb.txt/depth.txt associated as associate.py does, groundtruth, accelerometer.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/tum_trajectory.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// One Kinect accelerometer reading (TUM accelerometer.txt), sensor frame, m/s².
struct AccelSample {
  Timestamp t = 0;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
};

struct TumDatasetOptions {
  BadRecordPolicy policy;
  double max_difference_s = 0.02;  ///< colour/depth association window
  double depth_scale = 5000.0;
  int width = 640, height = 480;   ///< expected image size, checked when an image is loaded
  /// groundtruth.txt is read as the TUM scripts read it (sorted, a repeated stamp: the later line wins; the real
  /// fr2_desk groundtruth repeats one stamp); false makes a repeated or decreasing stamp an error.
  bool groundtruth_tum_tool_semantics = true;
  bool IsValid(std::string* error) const;
};

struct TumDataset {
  std::filesystem::path root;
  std::vector<RgbdFrame> frames;               ///< associated pairs, sorted by colour stamp; images load lazily
  std::optional<TumTrajectory> groundtruth;    ///< groundtruth.txt when present (T_w_c of the colour camera)
  std::vector<AccelSample> accelerometer;      ///< accelerometer.txt when present
  int unpaired_rgb = 0, unpaired_depth = 0;
  SkipReport skipped;
};

/// Reads a TUM folder; throws InputError naming file and line, or skips and counts with policy.skip_bad.
/// Image files are not opened here (only their existence is checked).
TumDataset load_tum_dataset(const std::filesystem::path& root, const TumDatasetOptions& options = {});

}  // namespace vinav

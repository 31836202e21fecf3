// Running the visual odometry over a TUM RGB-D folder: presets, config, and the per-frame results (reused by fusion).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vinav/frontend/feature_factory.h"
#include "vinav/frontend/visual_odometry.h"
#include "vinav/sensors/camera.h"
#include "vinav/sensors/imu_params.h"
#include "vinav/sensors/tum_dataset.h"
#include "vinav/estimation/alignment.h"
#include "vinav/estimation/fusion.h"

namespace vinav {

/// The named pipelines of `vinav run --method` (and of tests/accuracy/vo_accuracy.cpp):
///   default   — vinav's default descriptor, frame-to-keyframe + reprojection refinement over the 5 keyframes
///               nearest in pose (DESIGN.md "What a sparse RGB-D VO needs");
///   paper     — the paper's pipeline: its improved SIFT preset, frame-to-frame RANSAC with the paper's
///               angle-parametrised similarity adjustment (Φ, Ω, K, λ, ΔX) as the refit;
///   sift, orb — cv::SIFT / cv::ORB in the default (keyframe) pipeline;
///   sift-f2f  — the classic frame-to-frame cv::SIFT + RANSAC/Umeyama pipeline (BASELINES.md's row);
///   radial    — the radial ring descriptor in the default pipeline.
std::vector<std::string> vo_method_names();
/// Sets features and vo for the named method (features.method and the VO's mode/refit); false if unknown.
bool apply_vo_method(const std::string& name, FeatureOptions* features, VoOptions* vo);

/// A run configuration as read from a pipeline YAML (`--config`): camera, calibration, IMU, plus the sections
/// `features` and `vo` (every key optional; see config/pipelines/vo_default.yaml).
struct VoRunConfig {
  std::string method = "default";       ///< top-level `method:` (a vo_method_names() preset), applied before the keys
  CameraModel camera;
  bool has_camera = false;              ///< the file named a camera
  CameraImuCalibration calibration;
  FeatureOptions features;
  VoOptions vo;
  FusionOptions fusion;                 ///< filter, coupling, fusion sections (filter.imu = the imu section)
  AlignmentOptions alignment;
  std::vector<std::filesystem::path> sources;  ///< every file read, the pipeline file first
};

/// Reads a pipeline file; throws InputError (file, line, key) for unknown keys, wrong types, bad values.
/// The file`s `method:` preset is applied before its keys; method_override (`--method`) is applied after them.
VoRunConfig load_vo_run_config(const std::filesystem::path& file, const std::string& method_override = "");
/// The defaults of a method without any file.
VoRunConfig default_vo_run_config(const std::string& method = "default");

struct VoRunOptions {
  std::filesystem::path dataset;   ///< TUM folder (rgb.txt, depth.txt, optional groundtruth.txt)
  CameraModel camera;              ///< intrinsics and distortion of the colour camera
  FeatureOptions features;         ///< which extractor
  VoOptions vo;                    ///< the odometry
  int max_frames = 0;              ///< 0 = all associated frames
  bool skip_bad = false;           ///< skip and count bad records/images instead of failing
  bool pipelined = true;           ///< decode frame i + 2 and extract frame i + 1 on two workers while i is tracked
  bool IsValid(std::string* error) const;
};

/// What a VO run produced.
struct VoRunResult {
  std::vector<VoFrameResult> frames;            ///< one per processed frame, in order
  std::optional<TumTrajectory> groundtruth;     ///< the dataset's groundtruth.txt when present
  int dataset_frames = 0;                       ///< associated pairs in the folder
  int unpaired_rgb = 0, unpaired_depth = 0;
  int skipped_records = 0;                      ///< bad lines skipped by the readers (skip_bad)
  std::string extractor_name;
  double wall_s = 0.0;

  int failed() const;
  /// Reason text -> count, over failed frames.
  std::map<std::string, int> failure_reasons() const;
  /// T_w_c of the good frames, stamped with the colour stamps (what vo.tum holds).
  std::vector<StampedPose> trajectory() const;
  /// The absolute measurements (T_w_c) of every frame, failures included with their status (fusion input).
  std::vector<PoseMeasurement> absolute_measurements() const;
  /// The frame-to-frame motions T_prev_cur of the good frames after the first.
  std::vector<PoseMeasurement> relative_measurements() const;
};

/// Called after each frame: (result, index, total frames to process).
using VoFrameCallback = std::function<void(const VoFrameResult&, int, int)>;

/// Loads the folder, runs the odometry frame by frame and returns every result. Throws InputError for a bad
/// folder or (without skip_bad) a bad image; std::invalid_argument for invalid options.
VoRunResult run_visual_odometry(const VoRunOptions& options, const VoFrameCallback& on_frame = {});

/// Runs the odometry on frames already loaded (tests, benchmarks): same as run_visual_odometry's inner loop.
VoRunResult run_visual_odometry_on(const std::vector<RgbdFrame>& frames, const VoRunOptions& options,
                                   const VoFrameCallback& on_frame = {});

}  // namespace vinav

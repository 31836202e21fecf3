// Loading config/ (cameras, IMUs, camera-IMU calibration, pipelines) into the libraries' parameter structs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/estimation/alignment.h"
#include "vinav/estimation/coupling.h"
#include "vinav/estimation/filter.h"
#include "vinav/estimation/fusion.h"
#include "vinav/frontend/feature_factory.h"
#include "vinav/frontend/visual_odometry.h"
#include "vinav/sensors/camera.h"
#include "vinav/sensors/imu_params.h"

namespace vinav {

class ConfigReader;

/// Everything a run needs to know that is not data: sensors, calibration and every module's options.
///
/// A pipeline file (config/pipelines/*.yaml, every key in default.yaml) has the sections
///   camera, imu, calibration   each a path to a file of its own (relative to the pipeline file's folder) or the
///                              same keys inline as a map;
///   features, vo               FeatureOptions, VoOptions;
///   filter, coupling           fusion.filter, fusion.coupling (FilterOptions, CouplingOptions);
///   fusion                     the rest of FusionOptions (zero-velocity updates, standstill, record_imu_rate);
///   alignment                  AlignmentOptions (static coarse alignment at the start).
/// Keys are the field names, nested as the structs are (vo.ransac.refit.method, filter.fading.mode ...).
/// A missing section or key keeps the struct's default, so a file only needs what it changes; unknown keys,
/// wrong types and out-of-range values are errors naming file, line and key.
/// Each fact is written once: fusion.filter.imu is the imu section, fusion.coupling.T_b_c and .td_s are the
/// calibration's (none of them is a key of filter / coupling); the filter takes the SINS bias time constants from
/// the imu section itself.
struct PipelineConfig {
  CameraModel camera;                 ///< config/cameras/*.yaml
  ImuNoiseParams imu;                 ///< config/imus/*.yaml
  CameraImuCalibration calibration;   ///< T_b_c and td
  FeatureOptions features;            ///< frontend/feature_factory.h
  VoOptions vo;                       ///< frontend/visual_odometry.h
  FusionOptions fusion;               ///< estimation/fusion.h: filter, coupling, zero-velocity updates
  AlignmentOptions alignment;         ///< estimation/alignment.h

  /// Every file read to build this config, the pipeline file first (for summary.json: hash each with config_hash).
  std::vector<std::filesystem::path> sources;
};

/// Reads a camera file (config/cameras/*.yaml) and checks CameraModel::IsValid.
///
/// Keys: name (default: the file's stem), width, height, fx, fy, cx, cy (px), distortion: [k1, k2, p1, p2, k3]
/// (OpenCV order; write zeros for none), all required; depth_scale (raw units per metre), depth_min, depth_max (m),
/// depth_sigma_coeff (σz = coeff·z², m⁻¹) optional.
CameraModel load_camera(const std::filesystem::path& file);
/// Reads an IMU file (config/imus/*.yaml, Kalibr/EuRoC continuous-time densities) and checks ImuNoiseParams::IsValid.
///
/// Keys: name (default: the file's stem), rate_hz, gyro_noise_density (rad/s/√Hz), gyro_random_walk (rad/s²/√Hz),
/// accel_noise_density (m/s²/√Hz), accel_random_walk (m/s³/√Hz), all required; gyro_bias_tau, accel_bias_tau (s),
/// gyro_bias_init_sigma (rad/s), accel_bias_init_sigma (m/s²) optional.
ImuNoiseParams load_imu(const std::filesystem::path& file);
/// Reads a camera-IMU calibration file.
///
/// Keys (both optional: identity and 0 by default):
///   T_b_c: the camera optical frame C in the IMU body B, either
///          {q_xyzw: [qx, qy, qz, qw], p: [x, y, z]}  (Hamilton quaternion, norm within 1e-3 of 1, renormalised; m)
///          or a 4x4 matrix as 4 rows of 4 numbers (rotation orthonormal within 1e-4 and det +1, projected onto
///          SO(3); last row 0 0 0 1).
///          Kalibr's T_cam_imu is the inverse: T_c_b.
///   td_s:  time offset in seconds, t_imu = t_cam + td_s, |td_s| <= 1.
CameraImuCalibration load_calibration(const std::filesystem::path& file);
/// Reads a pipeline file (config/pipelines/*.yaml); see config/pipelines/default.yaml for every key.
PipelineConfig load_pipeline(const std::filesystem::path& file);

/// The same readers over an open map, for composing (e.g. a preset applied before the file's keys): they read
/// their keys and validate the struct (IsValid, an InputError at the map's line when it fails); they do not call
/// ConfigReader::finish(), the caller does once at the end.
void read_camera(ConfigReader& reader, CameraModel& camera);
void read_imu(ConfigReader& reader, ImuNoiseParams& imu);
void read_calibration(ConfigReader& reader, CameraImuCalibration& calibration);
void read_feature_options(ConfigReader& reader, FeatureOptions& options);
void read_vo_options(ConfigReader& reader, VoOptions& options);
/// Reads every key but imu (set by read_pipeline from the imu section); validated by read_pipeline.
void read_filter_options(ConfigReader& reader, FilterOptions& options);
/// Reads mode and flags; T_b_c and td_s are set by read_pipeline from the calibration section.
void read_coupling_options(ConfigReader& reader, CouplingOptions& options);
/// The `fusion` section: FusionOptions without filter and coupling (their own sections); validated by read_pipeline.
void read_fusion_options(ConfigReader& reader, FusionOptions& options);
void read_alignment_options(ConfigReader& reader, AlignmentOptions& options);
/// Reads every section of a pipeline map into config (keys absent keep config's values), propagates imu and
/// calibration into filter and coupling, and validates. Files named by path are added to config.sources.
void read_pipeline(ConfigReader& reader, PipelineConfig& config);

/// The configuration as a pipeline file: camera, imu and calibration inline, then every options key, with a
/// comment on each when `comments`. Loading the text gives the same configuration back (numbers are written as
/// the shortest text that reads back to the same value), so a run folder can keep the exact config it ran with.
std::string to_yaml(const PipelineConfig& config, bool comments = true);

/// One sensor's file (config/cameras/, config/imus/, a calibration file) as text that its loader reads back to the
/// same values (what a data set writes to describe itself: camera.yaml, imu.yaml, calibration.yaml).
std::string to_yaml(const CameraModel& camera, bool comments = true);
std::string to_yaml(const ImuNoiseParams& imu, bool comments = true);
std::string to_yaml(const CameraImuCalibration& calibration, bool comments = true);

/// FNV-1a 64-bit hash of the file's bytes as 16 lower-case hex digits (for summary.json). Throws InputError when
/// the file cannot be read.
std::string config_hash(const std::filesystem::path& file);

}  // namespace vinav

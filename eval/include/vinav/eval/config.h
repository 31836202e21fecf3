// Loading config/ (cameras, IMUs, camera-IMU calibration, pipelines) into the libraries' parameter structs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/imu_params.h"

namespace vinav {

class ConfigReader;

/// Everything a run needs to know that is not data: sensors, calibration and every module's options.
///
/// In a pipeline file, `camera`, `imu` and `calibration` are each either a path to a file of their own (relative to
/// the pipeline file's folder) or the same keys inline as a map. A missing section or key keeps the struct default.
struct PipelineConfig {
  CameraModel camera;                 ///< config/cameras/*.yaml
  ImuNoiseParams imu;                 ///< config/imus/*.yaml
  CameraImuCalibration calibration;   ///< T_b_c and td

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

/// The same readers over an open map, for composing: they read their keys, do not call finish().
/// Each also validates the struct (IsValid) and throws InputError at the map's line when it is not.
void read_camera(ConfigReader& reader, CameraModel& camera);
void read_imu(ConfigReader& reader, ImuNoiseParams& imu);
void read_calibration(ConfigReader& reader, CameraImuCalibration& calibration);

/// FNV-1a 64-bit hash of the file's bytes as 16 lower-case hex digits (for summary.json). Throws InputError when
/// the file cannot be read.
std::string config_hash(const std::filesystem::path& file);

}  // namespace vinav

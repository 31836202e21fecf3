// Loaders for config/: cameras, IMUs, camera-IMU calibration and pipeline files; the config hash for summary.json.
#include "vinav/eval/config/config.h"

#include <Eigen/SVD>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>

#include "vinav/eval/config/config_reader.h"
#include "vinav/eval/config/kinect_config.h"

namespace vinav {
namespace {

/// A sensor section's name in messages: "camera", or "camera (section 'camera')" inline in a pipeline file.
std::string sensor_what(const ConfigReader& r, const std::string& what) {
  return r.prefix().empty() ? what : what + " (section '" + r.prefix() + "')";
}

/// Default name of a camera or IMU: the file's stem for a file of its own, "<pipeline stem>.<section>" inline.
std::string default_name(const ConfigReader& r) {
  const std::string stem = r.file().stem().string();
  return r.prefix().empty() ? stem : stem + "." + r.prefix();
}

/// A rigid transform under key: {q_xyzw, p} or a 4x4 matrix (identity when absent).
Pose read_transform(ConfigReader& r, const std::string& key) {
  if (r.is_map(key)) {
    ConfigReader& s = r.section(key);
    std::array<double, 4> q{};
    std::array<double, 3> p{};
    s.require_array("q_xyzw", q);  // the unit-norm rule below bounds each component
    s.require_array("p", p);
    const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    if (std::abs(quat.norm() - 1.0) > 1e-3)
      s.fail("q_xyzw", "expected a unit quaternion (norm within 1e-3 of 1), got norm " + std::to_string(quat.norm()));
    return Pose(quat.normalized(), Vec3(p[0], p[1], p[2]));
  }
  Eigen::MatrixXd T;
  if (!r.is_sequence(key)) {
    if (r.has(key))
      r.fail(key, "expected {q_xyzw: [qx, qy, qz, qw], p: [x, y, z]} or a 4x4 matrix as 4 lists of 4 numbers");
    return Pose();
  }
  r.get_matrix(key, T, 4, 4);
  if (!(T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).isZero(0.0))
    r.fail(key, "the last row of a 4x4 transform must be 0 0 0 1");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-4 || R.determinant() < 0)
    r.fail(key, "the rotation block must be a rotation (orthonormal within 1e-4, det +1); max |RᵀR - I| = " +
                    std::to_string(orth) + ", det = " + std::to_string(R.determinant()));
  return Pose(Quat(nearest_rotation(R)), T.topRightCorner<3, 1>());
}

/// Reads a config file of its own into out with read, then rejects the keys read did not use.
template <typename T, typename Read>
void read_whole_file(const std::filesystem::path& file, T& out, Read read) {
  ConfigReader r = ConfigReader::open(file);
  read(r, out);
  r.finish();
}

/// A section that may be a path to a file of its own or an inline map: calls read on the right reader.
template <typename T, typename Read>
void read_file_or_inline(ConfigReader& r, const std::string& key, T& out, std::vector<std::filesystem::path>& sources,
                         Read read) {
  if (!r.has(key)) {
    r.section(key);  // records the key as absent
    return;
  }
  if (r.is_scalar(key)) {
    std::filesystem::path path;
    r.get_path(key, path);
    try {
      read_whole_file(path, out, read);
    } catch (const InputError& e) {
      // The sub-file's error already names the sub-file; say who referred to it when the file itself is missing.
      if (e.line() == 0 && e.file() == path)
        r.fail(key, "cannot use '" + path.string() + "': " + e.detail());
      throw;
    }
    sources.push_back(path);
    return;
  }
  if (!r.is_map(key)) r.fail(key, "expected a file path or an inline map of keys");
  read(r.section(key), out);
}

}  // namespace

void read_camera(ConfigReader& r, CameraModel& cam) {
  if (!r.get("name", cam.name)) cam.name = default_name(r);
  // The ranges are CameraModel::IsValid's: check_valid names the key that breaks one.
  r.require("width", cam.width);
  r.require("height", cam.height);
  r.require("fx", cam.fx);
  r.require("fy", cam.fy);
  r.require("cx", cam.cx);
  r.require("cy", cam.cy);
  r.require_array("distortion", cam.distortion);
  r.get("depth_scale", cam.depth_scale);
  r.get("depth_min", cam.depth_min);
  r.get("depth_max", cam.depth_max);
  r.get("depth_sigma_coeff", cam.depth_sigma_coeff);
  if (r.has("frame_disparity_sigma")) r.require_array("frame_disparity_sigma", cam.frame_disparity_sigma, Bounds::non_negative());
  check_valid(r, cam, sensor_what(r, "camera"));
}

void read_imu(ConfigReader& r, ImuNoiseParams& imu) {
  if (!r.get("name", imu.name)) imu.name = default_name(r);
  // The ranges are ImuNoiseParams::IsValid's: check_valid names the key that breaks one.
  r.require("rate_hz", imu.rate_hz);
  r.require("gyro_noise_density", imu.gyro_noise_density);
  r.require("gyro_random_walk", imu.gyro_random_walk);
  r.require("accel_noise_density", imu.accel_noise_density);
  r.require("accel_random_walk", imu.accel_random_walk);
  r.get("gyro_bias_tau", imu.gyro_bias_tau);
  r.get("accel_bias_tau", imu.accel_bias_tau);
  r.get("gyro_bias_init_sigma", imu.gyro_bias_init_sigma);
  r.get("accel_bias_init_sigma", imu.accel_bias_init_sigma);
  check_valid(r, imu, sensor_what(r, "IMU"));
}

void read_calibration(ConfigReader& r, CameraImuCalibration& calib) {
  calib.T_b_c = read_transform(r, "T_b_c");
  r.get("td_s", calib.td_s);
  check_valid(r, calib, sensor_what(r, "calibration"));
}

CameraModel load_camera(const std::filesystem::path& file) {
  CameraModel cam;
  read_whole_file(file, cam, read_camera);
  return cam;
}

ImuNoiseParams load_imu(const std::filesystem::path& file) {
  ImuNoiseParams imu;
  read_whole_file(file, imu, read_imu);
  return imu;
}

CameraImuCalibration load_calibration(const std::filesystem::path& file) {
  CameraImuCalibration calib;
  read_whole_file(file, calib, read_calibration);
  return calib;
}

void read_pipeline(ConfigReader& r, PipelineConfig& config) {
  read_file_or_inline(r, "camera", config.camera, config.sources, read_camera);
  read_file_or_inline(r, "imu", config.imu, config.sources, read_imu);
  read_file_or_inline(r, "calibration", config.calibration, config.sources, read_calibration);
  read_feature_options(r.section("features"), config.features);
  read_vo_options(r.section("vo"), config.vo);
  FusionOptions& fusion = config.fusion;
  read_filter_options(r.section("filter"), fusion.filter);
  read_coupling_options(r.section("coupling"), fusion.coupling);
  ConfigReader& fusion_section = r.section("fusion");
  read_fusion_options(fusion_section, fusion);
  read_alignment_options(r.section("alignment"), config.alignment);
  if (r.has("kinect")) {  // used by `vinav live` (load_kinect_overrides); checked here too: no run takes a bad one
    KinectOverrides kinect;
    read_kinect_overrides(r.section("kinect"), kinect);
  }
  // One fact, one place: the filter's IMU model is the imu section, the coupling's extrinsic the calibration.
  fusion.filter.imu = config.imu;
  fusion.coupling.T_b_c = config.calibration.T_b_c;
  fusion.coupling.td_s = config.calibration.td_s;
  check_valid(r.section("filter"), fusion.filter, "section 'filter'");
  check_valid(fusion_section, fusion, sensor_what(fusion_section, "fusion options"));
}

void read_kinect_overrides(ConfigReader& r, KinectOverrides& out) {
  if (r.has("ir")) {
    CameraModel ir;
    std::vector<std::filesystem::path> sources;
    read_file_or_inline(r, "ir", ir, sources, read_camera);
    out.ir = ir;
  }
  if (r.has("T_rgb_ir")) out.T_rgb_ir = read_transform(r, "T_rgb_ir");
  DisparityModel disparity;  // a key left out keeps the default coefficient
  const bool has_c0 = r.get("disparity_c0", disparity.c0);
  const bool has_c1 = r.get("disparity_c1", disparity.c1);
  if (has_c0 || has_c1) out.disparity = disparity;
  check_valid(r, out, "kinect");
}

bool KinectOverrides::IsValid(std::string* error) const {
  FieldCheck check(error);
  if (ir) check.member("ir", *ir);
  if (disparity) check.member("", *disparity);  // disparity_c0, disparity_c1 under their own keys
  return check.ok();
}

KinectOverrides load_kinect_overrides(const std::filesystem::path& pipeline_file) {
  ConfigReader r = ConfigReader::open(pipeline_file);
  KinectOverrides out;
  if (!r.has("kinect")) return out;
  ConfigReader& k = r.section("kinect");
  read_kinect_overrides(k, out);
  k.finish();
  return out;
}

PipelineConfig load_pipeline(const std::filesystem::path& file) {
  PipelineConfig config;
  config.sources.push_back(file);
  read_whole_file(file, config, read_pipeline);
  return config;
}

std::string config_hash(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, 0, "cannot open the file to hash it");
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ull;  // FNV-1a 64 prime
    }
  }
  if (in.bad()) throw InputError(file, 0, "read error while hashing");
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace vinav

// `vinav simulate imu`: an IMU log for a real trajectory (e.g. TUM motion capture) from a smoothing spline.
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "cli_command.h"
#include "commands.h"
#include "vinav/eval/config/config.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/pose_spline.h"
#include "vinav/sensors/time.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav::cli {
namespace {

struct SimImuCli {
  std::string trajectory, out, imu_file, calibration_file, compare_accel, json_out;
  double rate = 0.0, compare_window = 0.0, smoothing = 0.08, smoothing_weight = 1e-3, gravity = kStandardGravity;
  double td = std::numeric_limits<double>::quiet_NaN();
  int degree = 5;
  std::uint64_t seed = 1;
  bool no_noise = false, quiet = false;
};

std::vector<std::pair<Timestamp, Vec3>> read_accelerometer(const std::string& path) {
  // TUM accelerometer.txt: "t ax ay az" (the file on its own, without the data set folder around it).
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open the accelerometer file");
  std::vector<std::pair<Timestamp, Vec3>> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::string ts;
    Vec3 a;
    if (!(ss >> ts >> a.x() >> a.y() >> a.z()) || !a.allFinite())
      throw InputError(path, n, "expected 't ax ay az' with finite numbers");
    const auto t = parse_seconds_to_ns(ts);
    if (!t) throw InputError(path, n, "bad timestamp '" + ts + "'");
    if (!out.empty() && *t <= out.back().first) throw InputError(path, n, "stamps must increase");
    out.emplace_back(*t, a);
  }
  if (out.empty()) throw InputError(path, n, "no accelerometer samples");
  return out;
}

void run(const SimImuCli& c) {
  const TumTrajectory traj = read_tum_trajectory(c.trajectory);
  sim::PoseSplineOptions so;
  so.degree = c.degree;
  so.knot_spacing_s = c.smoothing;
  so.smoothing_weight = c.smoothing_weight;
  const sim::PoseSpline spline(traj.poses, so);
  ImuNoiseParams noise = c.imu_file.empty() ? sim::xsens_mti_noise() : load_imu(c.imu_file);
  CameraImuCalibration cal;
  if (!c.calibration_file.empty()) cal = load_calibration(c.calibration_file);
  if (!std::isnan(c.td)) cal.td_s = c.td;
  sim::ImuSynthOptions io;
  io.rate_hz = c.rate > 0 ? c.rate : noise.rate_hz;
  io.gravity_mps2 = c.gravity;
  io.td_s = cal.td_s;
  io.t0 = spline.t0();
  io.seed = c.seed;
  if (c.no_noise) io.white_noise = io.bias_drift = io.initial_bias = false;
  // The trajectory is of the frame the file names (TUM: the colour camera C); the IMU body is B = C · T_c_b.
  const sim::AttachedTrajectory body(spline, cal.T_b_c.inverse());
  const std::vector<ImuSample> imu = sim::synthesize_imu(body, noise, io);
  write_imu_csv(c.out, imu);
  if (!c.quiet)
    std::cerr << "vinav simulate imu: " << traj.poses.size() << " poses over " << spline.duration()
              << " s -> spline (degree " << so.degree << ", knots every " << so.knot_spacing_s
              << " s), fit residual RMS " << 1000.0 * spline.rms_position_residual() << " mm / "
              << spline.rms_rotation_residual() * 180.0 / 3.14159265358979 << " deg; " << imu.size()
              << " IMU samples at " << io.rate_hz << " Hz -> " << c.out << "\n";
  nlohmann::json j = {{"vinav_version", VINAV_VERSION},
                      {"trajectory", c.trajectory},
                      {"poses", traj.poses.size()},
                      {"spline", {{"degree", so.degree}, {"knot_spacing_s", so.knot_spacing_s},
                                  {"smoothing_weight", so.smoothing_weight},
                                  {"rms_position_residual_m", spline.rms_position_residual()},
                                  {"rms_rotation_residual_rad", spline.rms_rotation_residual()}}},
                      {"imu", {{"name", noise.name}, {"rate_hz", io.rate_hz}, {"samples", imu.size()},
                               {"noise", !c.no_noise}, {"seed", c.seed}, {"td_s", io.td_s}}}};
  if (!c.compare_accel.empty()) {
    const auto acc = read_accelerometer(c.compare_accel);
    // Compared in the trajectory's own frame (the accelerometer is rigidly mounted near the camera).
    const sim::AccelerometerFit f = sim::fit_accelerometer(spline, spline.t0(), acc, c.gravity, 0.1, 0.005, c.compare_window);
    const Vec3 rv = so3_log_matrix(f.R_s_x);
    std::cout << "accelerometer comparison (" << c.compare_accel << "): " << f.samples << " samples"
              << (c.compare_window > 0 ? ", both averaged over " + std::to_string(c.compare_window) + " s" : std::string())
              << "\n"
              << "  best time offset        " << f.time_offset_s << " s\n"
              << "  rotation sensor<-traj   " << rv.norm() * 180.0 / 3.14159265358979 << " deg about ["
              << rv.normalized().transpose() << "]\n"
              << "  bias                    [" << f.bias.transpose() << "] m/s^2\n"
              << "  RMS residual            " << f.rms << " m/s^2\n"
              << "  RMS, orientation only   " << f.rms_gravity_only << " m/s^2 (same fit with a_w = 0)\n"
              << "  RMS about the mean      " << f.rms_about_mean << " m/s^2\n";
    j["accelerometer_fit"] = {{"file", c.compare_accel}, {"samples", f.samples}, {"window_s", c.compare_window}, {"time_offset_s", f.time_offset_s},
                              {"rotation_deg", rv.norm() * 180.0 / 3.14159265358979},
                              {"bias", {f.bias.x(), f.bias.y(), f.bias.z()}}, {"rms_mps2", f.rms},
                              {"rms_orientation_only_mps2", f.rms_gravity_only},
                              {"rms_about_mean_mps2", f.rms_about_mean}};
  }
  if (!c.json_out.empty()) write_file_atomically(c.json_out, j.dump(2) + "\n");
}

}  // namespace

void add_simulate_imu_command(CLI::App& simulate) {
  const auto [cmd, c] = add_command<SimImuCli>(
      simulate, "imu", run,
      "Synthesise an IMU log (EuRoC CSV) for a real trajectory, e.g. TUM motion capture: a least-squares B-spline "
      "(degree 5) through the positions and through the quaternion components (normalised), whose derivatives give "
      "angular rate and specific force, then the noise of the IMU file. --smoothing is the knot spacing: larger is "
      "smoother.");
  cmd->add_option("--trajectory", c->trajectory, "TUM trajectory T_w_x (x: the camera for TUM groundtruth)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", c->out, "Output IMU CSV (EuRoC format)")->required();
  cmd->add_option("--imu", c->imu_file, "IMU noise file (config/imus/*.yaml); default: Xsens MTi")->check(CLI::ExistingFile);
  cmd->add_option("--seed", c->seed, "Seed of the noise streams")->capture_default_str();
  cmd->add_option("--rate", c->rate, "IMU rate, Hz (default: the IMU file's rate_hz, 100 for the built-in)");
  cmd->add_option("--smoothing", c->smoothing, "Knot spacing of the spline, s")->capture_default_str();
  cmd->add_option("--smoothing-weight", c->smoothing_weight, "Weight of the third-difference penalty")->capture_default_str();
  cmd->add_option("--degree", c->degree, "Spline degree, 3..7")->capture_default_str();
  cmd->add_option("--gravity", c->gravity, "|g|, m/s^2 (world z up)")->capture_default_str();
  cmd->add_option("--calibration", c->calibration_file,
                  "Camera-IMU calibration (T_b_c: the trajectory frame in the IMU body; td_s); default identity, 0")
      ->check(CLI::ExistingFile);
  cmd->add_option("--td", c->td, "Time offset, s (t_imu = t_traj + td); overrides the calibration file");
  cmd->add_flag("--no-noise", c->no_noise, "Exact rates and specific force: no noise, no biases");
  cmd->add_option("--compare-accel", c->compare_accel,
                  "A TUM accelerometer.txt: report how well the spline's specific force explains it (best constant "
                  "rotation, bias and time offset)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--compare-window", c->compare_window,
                  "With --compare-accel: average both signals over this many seconds first (0: raw)")
      ->capture_default_str();
  cmd->add_option("--json", c->json_out, "Write the spline, IMU and comparison figures as JSON");
  cmd->add_flag("--quiet", c->quiet, "No progress on stderr");
}

}  // namespace vinav::cli

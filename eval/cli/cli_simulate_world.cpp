// `vinav simulate world`: a synthetic RGB-D + IMU data set (TUM layout + EuRoC IMU CSV) with exact ground truth.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "cli_command.h"
#include "commands.h"
#include "vinav/eval/config/config.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/sim/world_dataset.h"

namespace vinav::cli {
namespace {

struct SimWorldCli {
  std::string scenario, out, camera_file, imu_file, calibration_file;
  double camera_hz = 1.0, imu_hz = 100.0, duration = 0.0, speed = 0.25;
  double td = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t seed = 1;
  bool lighting_changes = false, no_imu_noise = false, no_depth_noise = false, quiet = false;
  std::vector<double> frame_disparity_sigma;  ///< σ of the per-frame disparity offset, x tilt, y tilt (1/m); empty: off
};

nlohmann::json pose_json(const Pose& T) {
  return {{"q_xyzw", {T.q.x(), T.q.y(), T.q.z(), T.q.w()}}, {"p", {T.p.x(), T.p.y(), T.p.z()}}};
}

void run(const SimWorldCli& c) {
  sim::SimWorldOptions o;
  std::vector<Eigen::Vector2d> waypoints;
  std::string scenario_desc;
  if (c.scenario == "line" || c.scenario == "ellipse" || c.scenario == "polygon") {
    waypoints = sim::paper_waypoints(c.scenario);
    o.path.closed = sim::paper_scenario_closed(c.scenario);
    scenario_desc = "paper scenario '" + c.scenario + "' (true waypoints of paper_tables/" + c.scenario +
                    "_control_points.csv)";
  } else {
    if (!std::filesystem::is_regular_file(c.scenario))
      throw std::invalid_argument("--scenario must be line, ellipse, polygon or a waypoint file; '" + c.scenario +
                                  "' is none of these");
    waypoints = sim::read_waypoints(c.scenario);
    o.path.closed = (waypoints.front() - waypoints.back()).norm() < 1e-6;
    scenario_desc = "waypoint file " + c.scenario + (o.path.closed ? " (a loop)" : " (open path)");
  }
  o.seed = c.seed;
  o.camera_hz = c.camera_hz;
  o.lighting_changes = c.lighting_changes;
  o.path.speed_mps = c.speed;
  o.path.duration_s = c.duration;
  if (!c.camera_file.empty()) o.camera = load_camera(c.camera_file);
  if (!c.imu_file.empty()) o.imu = load_imu(c.imu_file);
  if (!c.calibration_file.empty()) {
    const CameraImuCalibration cal = load_calibration(c.calibration_file);
    o.T_b_c = cal.T_b_c;
    o.imu_synth.td_s = cal.td_s;
  }
  if (!std::isnan(c.td)) o.imu_synth.td_s = c.td;
  o.imu_synth.rate_hz = c.imu_hz;
  o.imu.rate_hz = c.imu_hz;
  if (c.no_imu_noise) {
    o.imu_synth.white_noise = o.imu_synth.bias_drift = o.imu_synth.initial_bias = false;
  }
  if (c.no_depth_noise) {
    o.render.depth_noise = false;
    o.render.disparity_step = 0;
    o.render.depth_edges = false;
    o.render.dropout = 0;
    o.render.grazing_cos_min = 0;
  }
  if (!c.frame_disparity_sigma.empty()) {
    o.render.frame_disparity_offset_sigma = c.frame_disparity_sigma[0];
    o.render.frame_disparity_tilt_x_sigma = c.frame_disparity_sigma[1];
    o.render.frame_disparity_tilt_y_sigma = c.frame_disparity_sigma[2];
  }
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  // The world describes its own depth: its camera.yaml carries the error it was rendered with.
  o.camera.frame_disparity_sigma = {o.render.frame_disparity_offset_sigma, o.render.frame_disparity_tilt_x_sigma,
                                    o.render.frame_disparity_tilt_y_sigma};

  const auto t_start = std::chrono::steady_clock::now();
  int last_pct = -1;
  const sim::SimWorldResult r = sim::write_sim_world(c.out, waypoints, o, [&](int done, int total) {
    const int pct = 100 * done / total;
    if (!c.quiet && (pct / 10 != last_pct / 10 || done == total)) {
      std::cerr << "vinav simulate world: frame " << done << "/" << total << "\n";
      last_pct = pct;
    }
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  const ImuNoiseParams& n = o.imu;
  nlohmann::json j = {
      {"vinav_version", VINAV_VERSION},
      {"generator", "vinav simulate world"},
      {"scenario", c.scenario},
      {"waypoints", nlohmann::json::array()},
      {"closed_path", o.path.closed},
      {"seed", c.seed},
      {"t0_ns", o.t0},
      {"camera_hz", o.camera_hz},
      {"frames", r.frames},
      {"duration_s", r.duration_s},
      {"path_length_m", r.path_length_m},
      {"speed_mps", {{"nominal", o.path.speed_mps}, {"min", r.min_speed_mps}, {"max", r.max_speed_mps}}},
      {"jitter", {{"roll_amplitude_rad", o.path.roll_amplitude_rad}, {"pitch_amplitude_rad", o.path.pitch_amplitude_rad},
                  {"freq_hz", {o.path.jitter_freq1_hz, o.path.jitter_freq2_hz}}}},
      {"body_height_m", o.path.body_height_m},
      {"camera",
       {{"name", o.camera.name}, {"width", o.camera.width}, {"height", o.camera.height}, {"fx", o.camera.fx},
        {"fy", o.camera.fy}, {"cx", o.camera.cx}, {"cy", o.camera.cy}, {"distortion", o.camera.distortion},
        {"depth_scale", o.camera.depth_scale}, {"depth_min", o.camera.depth_min}, {"depth_max", o.camera.depth_max},
        {"depth_sigma_coeff", o.camera.depth_sigma_coeff}, {"frame_disparity_sigma", o.camera.frame_disparity_sigma}}},
      {"depth_model",
       {{"noise", o.render.depth_noise}, {"disparity_step", o.render.disparity_step}, {"edges", o.render.depth_edges},
        {"projector_baseline_m", o.render.projector_baseline_m}, {"grazing_cos_min", o.render.grazing_cos_min},
        {"dropout", o.render.dropout},
        {"frame_disparity_sigma",
         {o.render.frame_disparity_offset_sigma, o.render.frame_disparity_tilt_x_sigma,
          o.render.frame_disparity_tilt_y_sigma}},
        {"valid_fraction_mean", r.valid_depth_fraction}}},
      {"lighting_changes", o.lighting_changes},
      {"imu",
       {{"name", n.name}, {"rate_hz", o.imu_synth.rate_hz}, {"gravity_mps2", o.imu_synth.gravity_mps2},
        {"gyro_noise_density", n.gyro_noise_density}, {"gyro_random_walk", n.gyro_random_walk},
        {"accel_noise_density", n.accel_noise_density}, {"accel_random_walk", n.accel_random_walk},
        {"gyro_bias_tau", n.gyro_bias_tau}, {"accel_bias_tau", n.accel_bias_tau},
        {"gyro_bias_init_sigma", n.gyro_bias_init_sigma}, {"accel_bias_init_sigma", n.accel_bias_init_sigma},
        {"white_noise", o.imu_synth.white_noise}, {"bias_drift", o.imu_synth.bias_drift},
        {"initial_bias", o.imu_synth.initial_bias}, {"samples", r.imu_samples}}},
      {"calibration", {{"T_b_c", pose_json(o.T_b_c)}, {"td_s", o.imu_synth.td_s}}},
      {"scene_boxes", r.scene_boxes},
      {"timing_s", {{"render", r.seconds_render}, {"write_png", r.seconds_write}, {"total", wall}}},
  };
  for (const auto& w : waypoints) j["waypoints"].push_back({w.x(), w.y()});
  write_file_atomically(std::filesystem::path(c.out) / "parameters.json", j.dump(2) + "\n");

  // The data set describes itself in config/ format: `vinav run --dataset` reads these three files.
  const std::filesystem::path out_dir = c.out;
  CameraImuCalibration calibration;
  calibration.T_b_c = o.T_b_c;
  calibration.td_s = o.imu_synth.td_s;
  write_file_atomically(out_dir / "calibration.yaml",
                        "# Camera-IMU calibration of this simulated data set (vinav simulate world).\n" +
                            to_yaml(calibration));
  write_file_atomically(out_dir / "camera.yaml",
                        "# The camera this simulated data set was rendered with (vinav simulate world).\n" +
                            to_yaml(o.camera));
  write_file_atomically(out_dir / "imu.yaml",
                        "# The IMU noise this simulated data set was made with (vinav simulate world).\n" +
                            to_yaml(o.imu));

  std::string readme =
      "# Simulated RGB-D + IMU data set\n\n"
      "Made by `vinav simulate world` (vinav " VINAV_VERSION "): " + scenario_desc + ", seed " + std::to_string(c.seed) +
      ".\nEvery parameter is in `parameters.json`.\n\n"
      "| file | what |\n|---|---|\n"
      "| `rgb/`, `depth/`, `rgb.txt`, `depth.txt` | rendered 640x480 colour and 16-bit depth (scale 5000), TUM layout, camera clock |\n"
      "| `groundtruth.txt` | T_w_c of the colour camera (TUM format) at every camera stamp and on a 100 Hz grid |\n"
      "| `groundtruth_body.tum` | T_w_b of the IMU body, same stamps |\n"
      "| `imu.csv` | EuRoC IMU CSV, IMU clock: t_imu = t_cam + td |\n"
      "| `imu_biases.csv` | the true gyro and accelerometer biases of every IMU sample |\n"
      "| `calibration.yaml`, `camera.yaml`, `imu.yaml` | T_b_c and td, the camera, the IMU noise, in config/ format "
      "(`vinav run --dataset` reads them) |\n\n"
      "World: z up, gravity (0, 0, -" + std::to_string(o.imu_synth.gravity_mps2) +
      ") m/s^2, floor at z = 0. Camera: optical frame (x right, y down, z forward), intrinsics and distortion in "
      "parameters.json (`camera`).\n";
  write_file_atomically(std::filesystem::path(c.out) / "README.md", readme);

  if (!c.quiet)
    std::cerr << "vinav simulate world: " << r.frames << " frames, " << r.imu_samples << " IMU samples, "
              << r.duration_s << " s, path " << r.path_length_m << " m, " << r.scene_boxes << " scene boxes, depth valid "
              << 100.0 * r.valid_depth_fraction << " %; render " << r.seconds_render << " s, PNG " << r.seconds_write
              << " s, total " << wall << " s -> " << c.out << "\n";
}

}  // namespace

void add_simulate_world_command(CLI::App& simulate) {
  const auto [cmd, c] = add_command<SimWorldCli>(
      simulate, "world", run,
      "Render a synthetic RGB-D + IMU data set of a robot driving through a furnished room: TUM layout (rgb/, "
      "depth/, rgb.txt, depth.txt, groundtruth.txt of the camera), imu.csv (EuRoC), imu_biases.csv, "
      "parameters.json. The robot drives a C2 spline through the waypoints at constant speed, heading along the "
      "path, with small pitch/roll jitter; the IMU gets exact specific force and angular rate plus the noise of the "
      "IMU file. Deterministic for a seed.");
  cmd->add_option("--scenario", c->scenario,
                  "line | ellipse | polygon (the paper's true waypoints) or a waypoint file (x,y per line; a loop when "
                  "the last point equals the first)")
      ->required();
  cmd->add_option("--out", c->out, "Output folder (created)")->required();
  cmd->add_option("--camera-hz", c->camera_hz, "Camera rate, Hz (the paper: 1; Kinect: 30)")->capture_default_str();
  cmd->add_option("--imu-hz", c->imu_hz, "IMU rate, Hz")->capture_default_str();
  cmd->add_option("--seed", c->seed, "Seed of everything random (room, jitter, noise, lighting)")->capture_default_str();
  cmd->add_option("--duration", c->duration,
                  "Seconds to drive (0: one pass; loops repeat, an open path must fit)")->capture_default_str();
  cmd->add_option("--speed", c->speed, "Nominal speed along the path, m/s (the paper: 0.2-0.3)")->capture_default_str();
  cmd->add_flag("--lighting-changes", c->lighting_changes, "Vary exposure, tint and each light between frames");
  cmd->add_option("--camera", c->camera_file, "Camera file (config/cameras/*.yaml); default: TUM Freiburg 1 Kinect v1")
      ->check(CLI::ExistingFile);
  cmd->add_option("--imu", c->imu_file, "IMU noise file (config/imus/*.yaml); default: Xsens MTi (xsens_mti.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--calibration", c->calibration_file,
                  "Camera-IMU calibration file (T_b_c, td_s); default: camera looking forward, 10 cm ahead of and 20 cm "
                  "above the IMU, td = 0")
      ->check(CLI::ExistingFile);
  cmd->add_option("--td", c->td, "Camera-IMU time offset, s (t_imu = t_cam + td); overrides the calibration file");
  cmd->add_flag("--no-imu-noise", c->no_imu_noise, "Exact IMU: no white noise, no biases");
  cmd->add_flag("--no-depth-noise", c->no_depth_noise, "Exact depth: no noise, quantisation, edges or dropouts");
  cmd->add_option("--frame-disparity-sigma", c->frame_disparity_sigma,
                  "OFFSET,TILT_X,TILT_Y: a depth error each frame shares, sigma of its disparity offset and tilts, 1/m "
                  "(off by default; fr1_xyz measured without ground truth: 7.6e-3,6.5e-3,14.9e-3, README \"What the "
                  "VO's covariance misses\")")
      ->expected(3)
      ->delimiter(',');
  cmd->add_flag("--quiet", c->quiet, "No progress on stderr");
}

}  // namespace vinav::cli

// The fusion flags of `vinav run` (--imu, --poses, --fading, ...) mapped onto the RunConfig, where given.
#include "fusion_options.h"

namespace vinav::cli {

void add_fusion_options(CLI::App& run, FusionFlags& o) {
  run.add_option("--imu", o.imu, "IMU CSV (EuRoC `timestamp[ns],wx,wy,wz,ax,ay,az` or plain seconds): fuse")
      ->check(CLI::ExistingFile);
  run.add_option("--poses", o.poses, "TUM file of body pose fixes T_w_b to fuse instead of images")
      ->check(CLI::ExistingFile);
  run.add_option("--pose-sigma-m", o.pose_sigma_m, "sigma per axis of a fix position (m)")->capture_default_str();
  run.add_option("--pose-sigma-deg", o.pose_sigma_deg, "sigma per axis of a fix rotation (deg)")
      ->capture_default_str();
  run.add_option("--imu-config", o.imu_config,
                 "IMU noise YAML (config/imus/*.yaml); beats --config's imu and the data set's imu.yaml; default: "
                 "EuRoC ADIS16448 densities")
      ->check(CLI::ExistingFile);
  run.add_option("--gyro-noise-scale", o.gyro_noise_scale,
                 "multiplies the gyro noise density in Q (default: --config's filter.gyro_noise_scale, else 1; "
                 "EuRoC V1_01 with its ADIS16448 file: 3, config/pipelines/euroc_v1_01.yaml)");
  run.add_option("--accel-noise-scale", o.accel_noise_scale,
                 "multiplies the accel noise density in Q (default: --config's filter.accel_noise_scale, else 1; "
                 "EuRoC V1_01: 10)");
  run.add_option("--fading", o.fading, "adaptive fading: off (plain EKF) | single | group (default: --config's, else off)")
      ->check(CLI::IsMember({"off", "single", "group"}));
  run.add_option("--iterations", o.iterations,
                 "iterated EKF: each pose measurement re-linearised at the updated estimate, at most N "
                 "linearisations (1: EKF; default: --config's filter.max_iterations, else 1)")
      ->check(CLI::Range(1, 20));
  run.add_option("--coupling", o.coupling,
                 "loose coupling: auto (relative for visual odometry, absolute for --poses fixes and --smooth) | "
                 "absolute | relative (stochastic clone) | offset (absolute against a drifting VO world, its offset "
                 "a filter state) (default: --config's, else auto)")
      ->check(CLI::IsMember(coupling_mode_names()));
  run.add_option("--td", o.td_s, "camera-IMU time offset td (s): t_imu = t_cam + td; beats the calibration's td_s");
  run.add_flag("!--no-robust", o.robust, "apply every epoch as is (no Huber weighting, no outlier rejection)");
  run.add_flag("--zupt", o.zupt, "zero-velocity updates while the IMU detects standstill");
  run.add_flag("--ground-vehicle", o.ground_vehicle,
               "a wheeled robot on a floor: no sideways or vertical body velocity (fusion.ground_vehicle_*)");
  run.add_flag("--smooth", o.smooth,
               "also write smoothed.tum: an RTS smoother over the forward run (a batch check; absolute coupling)");
  run.add_option("--smoother", o.graph.smoother,
                 "also the Ceres graph smoothers: window (window.tum causal, window_lag.tum fixed lag) | batch "
                 "(batch.tum) | both; same IMU, measurements, start and noise as the filter")
      ->check(CLI::IsMember({"window", "batch", "both"}));
  run.add_option("--window-size", o.graph.window_size, "keyframes N of the sliding window")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  run.add_flag("--estimate-td", o.graph.estimate_td,
               "the graph smoothers estimate the camera-IMU offset td (online temporal calibration), starting from "
               "the configured td (--td, the calibration's td_s); the result and its sigma in summary.json");
  run.add_option("--td-sigma", o.graph.td_sigma_s, "prior sigma of td around its starting value (s), with --estimate-td")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  run.add_option("--graph-huber", o.graph.huber_probability,
                 "Huber threshold of the graph smoothers' pose factors as a probability p (sqrt(chi2(6, p)) sigma; 0: "
                 "no robust loss); default: the filter's (none with --no-robust, else filter.robust.huber_probability)")
      ->check(CLI::Range(0.0, 0.999999));
  run.add_option("--init", o.init,
                 "initial state: auto | static (coarse alignment) | first-fix | level (the IMU's start alone) | batch "
                 "(visual odometry moving at the start: the first --init-span s solved as a Ceres batch, the filter "
                 "started from its last state; auto does this for the relative coupling when the IMU log has no static start)")
      ->check(CLI::IsMember({"auto", "static", "first-fix", "level", "batch"}))
      ->capture_default_str();
  run.add_option("--init-span", o.init_span_s, "span of the batch start (s from the start)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  run.add_option("--init-state", o.init_state,
                 "state CSV (t,p,q_wxyz,v,bg,ba; e.g. EuRoC state_20hz.csv) to take the initial v and biases from")
      ->check(CLI::ExistingFile);
}

void apply_fusion_flags(const CLI::App& run, const FusionFlags& o, RunConfig& c) {
  auto given = [&](const char* flag) { return run.get_option(flag)->count() > 0; };
  c.imu = o.imu;
  c.poses = o.poses;
  c.init_state = o.init_state;
  c.pose_sigma_m = o.pose_sigma_m;
  c.pose_sigma_deg = o.pose_sigma_deg;
  parse_fusion_init(o.init, &c.init);
  c.init_span_s = o.init_span_s;
  FusionOptions& f = c.pipeline.fusion;
  if (given("--gyro-noise-scale")) f.filter.gyro_noise_scale = o.gyro_noise_scale;
  if (given("--accel-noise-scale")) f.filter.accel_noise_scale = o.accel_noise_scale;
  if (given("--fading")) parse_fading_mode(o.fading, &f.filter.fading.mode);
  if (given("--iterations")) f.filter.max_iterations = o.iterations;
  if (given("--coupling")) parse_coupling_mode(o.coupling, &f.coupling.mode);
  if (given("--no-robust")) f.filter.robust.mode = RobustOptions::Mode::Off;
  if (given("--zupt")) f.zupt = true;
  if (given("--ground-vehicle")) f.ground_vehicle = true;
  if (given("--smooth")) f.smooth = true;
  if (given("--td")) c.pipeline.calibration.td_s = o.td_s;
  c.graph = o.graph;
}

}  // namespace vinav::cli

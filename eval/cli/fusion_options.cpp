// The fusion flags of `vinav run` (--imu, --poses, --fading, ...) mapped onto FusionCliOptions.
#include "fusion_options.h"

namespace vinav::cli {

void add_fusion_options(CLI::App& run, FusionCliOptions& o) {
  run.add_option("--imu", o.imu_path, "IMU CSV (EuRoC `timestamp[ns],wx,wy,wz,ax,ay,az` or plain seconds): fuse")
      ->check(CLI::ExistingFile);
  run.add_option("--poses", o.poses_path, "TUM file of body pose fixes T_w_b to fuse instead of images")
      ->check(CLI::ExistingFile);
  run.add_option("--pose-sigma-m", o.pose_sigma_m, "sigma per axis of a fix position (m)")->capture_default_str();
  run.add_option("--pose-sigma-deg", o.pose_sigma_deg, "sigma per axis of a fix rotation (deg)")
      ->capture_default_str();
  run.add_option("--imu-config", o.imu_config,
                 "IMU noise YAML (config/imus/*.yaml); default: --config's imu, else EuRoC ADIS16448")
      ->check(CLI::ExistingFile);
  run.add_option("--gyro-noise-scale", o.gyro_noise_scale,
                 "multiplies the gyro noise density in Q (with --config: the file's filter.gyro_noise_scale "
                 "unless given)")
      ->capture_default_str();
  run.add_option("--accel-noise-scale", o.accel_noise_scale,
                 "multiplies the accel noise density in Q (with --config: the file's filter.accel_noise_scale "
                 "unless given)")
      ->capture_default_str();
  run.add_option("--fading", o.fading, "adaptive fading: off (plain EKF) | single | group")
      ->check(CLI::IsMember({"off", "single", "group"}))
      ->capture_default_str();
  run.add_option("--coupling", o.coupling, "loose coupling: absolute | relative (stochastic clone)")
      ->check(CLI::IsMember({"absolute", "relative"}))
      ->capture_default_str();
  run.add_option("--td", o.td_s, "camera-IMU time offset td (s): t_imu = t_cam + td")->capture_default_str();
  run.add_flag("!--no-robust", o.robust, "apply every epoch as is (no Huber weighting, no outlier rejection)");
  run.add_flag("--zupt", o.zupt, "zero-velocity updates while the IMU detects standstill");
  run.add_flag("--smooth", o.smooth,
               "also write smoothed.tum: an RTS smoother over the forward run (a batch check; absolute coupling)");
  run.add_option("--smoother", o.graph.smoother,
                 "also the Ceres graph smoothers: window (window.tum causal, window_lag.tum fixed lag) | batch "
                 "(batch.tum) | both; same IMU, measurements, start and noise as the filter")
      ->check(CLI::IsMember({"window", "batch", "both"}));
  run.add_option("--window-size", o.graph.window_size, "keyframes N of the sliding window")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  run.add_option("--init", o.init, "initial state: auto | static (coarse alignment) | first-fix")
      ->check(CLI::IsMember({"auto", "static", "first-fix"}))
      ->capture_default_str();
  run.add_option("--init-state", o.init_state,
                 "state CSV (t,p,q_wxyz,v,bg,ba; e.g. EuRoC state_20hz.csv) to take the initial v and biases from")
      ->check(CLI::ExistingFile);
  // Which of them were given, so that a pipeline file's values survive the flags' defaults (FusionCliOptions::base).
  for (const char* flag : {"--gyro-noise-scale", "--accel-noise-scale", "--fading", "--coupling", "--td",
                           "--no-robust", "--zupt"}) {
    CLI::Option* opt = run.get_option(flag);
    opt->trigger_on_parse();
    opt->each([&o, flag](const std::string&) { o.given.insert(flag); });
  }
}

}  // namespace vinav::cli

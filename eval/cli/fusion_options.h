// The fusion flags of `vinav run` (--imu, --poses, --fading, ...): their values and how they reach the RunConfig.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "vinav/eval/config/run_config.h"

namespace vinav::cli {

/// The fusion flags as parsed; defaults are those of RunConfig, so an absent flag changes nothing.
struct FusionFlags {
  std::string imu, poses, imu_config, init_state;
  double pose_sigma_m = RunConfig{}.pose_sigma_m, pose_sigma_deg = RunConfig{}.pose_sigma_deg;
  double init_span_s = RunConfig{}.init_span_s;
  double gyro_noise_scale = 1.0, accel_noise_scale = 1.0, td_s = 0.0;
  int iterations = 1;
  std::string fading = "off", coupling = "auto", init = "auto";
  bool robust = true, zupt = false, ground_vehicle = false, smooth = false;
  GraphRunOptions graph;  ///< --smoother, --window-size
};

/// Adds --imu, --poses, --pose-sigma-m, --pose-sigma-deg, --imu-config, --gyro-noise-scale, --accel-noise-scale,
/// --fading, --iterations, --coupling, --td, --no-robust, --zupt, --ground-vehicle, --smooth, --smoother, --window-size, --init, --init-span, --init-state to `run`.
void add_fusion_options(CLI::App& run, FusionFlags& flags);

/// Sets in config what the fusion flags given on the command line say (the files: RunConfigFiles).
void apply_fusion_flags(const CLI::App& run, const FusionFlags& flags, RunConfig& config);

}  // namespace vinav::cli

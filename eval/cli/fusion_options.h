// The fusion flags of `vinav run`, shared by the subcommands that fuse (internal to eval/cli).
#pragma once

#include <CLI/CLI.hpp>

#include "vinav/eval/run/fusion_run.h"

namespace vinav::cli {

/// Adds --imu, --poses, --pose-sigma-m, --pose-sigma-deg, --imu-config, --gyro-noise-scale, --accel-noise-scale,
/// --fading, --coupling, --td, --no-robust, --zupt, --smooth, --init, --init-state to `run`.
void add_fusion_options(CLI::App& run, FusionCliOptions& options);

}  // namespace vinav::cli

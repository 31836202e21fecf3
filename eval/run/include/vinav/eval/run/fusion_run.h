// `vinav run` fusion part: IMU + pose fixes or visual poses through the error-state AFEKF into a run folder.
//
// Two uses, one function:
//   vinav run --imu IMU.csv --poses FIXES.tum --out DIR          fixes T_w_b from a file (no images; EuRoC)
//   vinav run --dataset TUM_DIR --imu IMU.csv --out DIR          the visual odometry's PoseMeasurements (camera C)
// Writes into DIR: fused.tum (IMU rate, body B in W), fused_frames.tum (at the camera / fix stamps, camera frame
// through T_b_c), with --smooth smoothed.tum (RTS smoother, IMU rate; absolute coupling), filter.csv (`t,nis,dof,gated,lambda,` then the 15 state sigmas, one row per measurement epoch,
// coasting epochs with dof 0); the epochs are returned for plots (filter.png: vinav/eval/report/fusion_plot.h),
// and adds a "fusion" object to DIR/summary.json (created when absent, otherwise
// read, extended and rewritten atomically — call run_fusion after writing the rest of summary.json).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "vinav/estimation/alignment.h"
#include "vinav/estimation/fusion.h"
#include "vinav/eval/run/graph_run.h"

#include "vinav/sensors/imu_params.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// The command-line options of the fusion part of `vinav run` (filled by add_fusion_options).
struct FusionCliOptions {
  std::string imu_path;               ///< --imu: EuRoC or plain IMU CSV; empty = no fusion
  std::string poses_path;             ///< --poses: TUM file of T_w_b fixes (body frame), instead of VO
  double pose_sigma_m = 0.01;         ///< --pose-sigma-m: σ per axis of a fix position (m)
  double pose_sigma_deg = 0.5;        ///< --pose-sigma-deg: σ per axis of a fix rotation (deg)
  std::string imu_config;             ///< --imu-config: YAML (config/imus/*.yaml); empty = EuRoC ADIS16448 values
  double gyro_noise_scale = 3.0;      ///< --gyro-noise-scale: × gyro noise density (EuRoC: 3, by innovation likelihood)
  double accel_noise_scale = 10.0;    ///< --accel-noise-scale: × accel noise density (EuRoC: 10)
  std::string fading = "off";         ///< --fading off|single|group
  std::string coupling = "absolute";  ///< --coupling absolute|relative
  double td_s = 0.0;                  ///< --td: camera–IMU time offset, t_imu = t_cam + td (s)
  bool robust = true;                 ///< --robust/--no-robust: Huber-weighted R + gross-outlier rejection
  bool zupt = false;                  ///< --zupt: zero-velocity updates on detected standstill
  bool smooth = false;                ///< --smooth: also write smoothed.tum (RTS smoother over the forward run)
  GraphRunOptions graph;              ///< --smoother window|batch|both, --window-size (graph_run.h)
  std::string init = "auto";          ///< --init auto|static|first-fix: static alignment or the first fix
  std::string init_state;             ///< --init-state: a state_20hz-style CSV to take v and biases from (tests)
  bool quiet = false;                 ///< progress on stderr unless set (the run command's --quiet)
  /// The pipeline file's filter, coupling, fusion (and imu) sections when `--config` was given; the flags above
  /// then override it only where they were given on the command line (listed in `given`).
  std::optional<FusionOptions> base;
  std::optional<AlignmentOptions> base_alignment;
  std::set<std::string> given;        ///< the fusion flags given on the command line (filled by add_fusion_options)
  bool IsValid(std::string* error) const;
  /// The filter, coupling and fusion options this run uses: `base` (or the command-line defaults) with the given flags.
  FusionOptions effective() const;
  /// effective().coupling.mode without reading any file (which measurements the VO must hand over).
  CouplingOptions::Mode coupling_mode() const;
  /// Whether a flag's value applies: always without a pipeline file, otherwise only when it was given.
  bool uses(const char* flag) const;
};

/// What a fusion run did; also written as summary.json["fusion"].
struct FusionRunSummary {
  int imu_samples = 0, epochs = 0, applied = 0, huber_weighted = 0, rejected = 0, coasting = 0, zupts = 0;
  int reanchors = 0;
  double nis_mean = 0.0;       ///< over applied epochs (NIS after fading, before the Huber weight)
  double lambda_mean = 1.0;    ///< mean over epochs of the largest fading factor applied
  double seconds_cpu = 0.0;    ///< filter time only (no I/O)
  nlohmann::json json;         ///< the summary.json["fusion"] object
  std::vector<EpochReport> epoch_reports;  ///< one per measurement epoch (what filter.csv holds)
  std::string plot_title;      ///< a title for plots of this run (vinav/eval/report/fusion_plot.h)
};

/// Runs the filter over the IMU log and either the --poses fixes (vo == nullptr) or the given visual measurements
/// (camera frame: T_w_c when absolute, T_ref_cur when relative; stamps on the camera clock, shifted by td).
/// calib.T_b_c maps the camera into the body (identity for --poses fixes, which are already T_w_b).
/// Throws InputError for bad files, std::runtime_error when the filter loses positive definiteness.
FusionRunSummary run_fusion(const FusionCliOptions& options, const std::filesystem::path& out_dir,
                            const std::vector<PoseMeasurement>* vo = nullptr,
                            const CameraImuCalibration& calib = {});

}  // namespace vinav

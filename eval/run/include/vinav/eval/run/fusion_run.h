// `vinav run` fusion part: IMU + pose fixes or visual poses through the error-state AFEKF into a run folder.
//
// Two uses, one function:
//   vinav run --imu IMU.csv --poses FIXES.tum --out DIR          fixes T_w_b from a file (no images; EuRoC)
//   vinav run --dataset TUM_DIR --imu IMU.csv --out DIR          the visual odometry's PoseMeasurements (camera C)
// Writes into DIR, each appended and flushed as it comes: fused.tum (IMU rate, body B in W), fused_frames.tum (at
// the camera / fix stamps, camera frame through T_b_c), filter.csv (`t,nis,dof,gated,lambda,` then the 15 state
// sigmas, one row per measurement epoch, coasting epochs with dof 0); with smoothing smoothed.tum (RTS smoother,
// IMU rate; absolute coupling) at the end. The epochs and the summary.json["fusion"] object are returned
// (run_pipeline.h writes summary.json; filter.png: vinav/eval/report/fusion_plot.h).
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vinav/eval/config/run_config.h"
#include "vinav/estimation/fusion.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// What a fusion run did; also written as summary.json["fusion"].
struct FusionRunSummary {
  int imu_samples = 0, epochs = 0, applied = 0, huber_weighted = 0, rejected = 0, coasting = 0, zupts = 0;
  int ground_vehicle_updates = 0;
  int reanchors = 0;
  double nis_mean = 0.0;       ///< over applied epochs (NIS after fading, before the Huber weight)
  double lambda_mean = 1.0;    ///< mean over epochs of the largest fading factor applied
  double seconds_cpu = 0.0;    ///< filter time only (no I/O)
  nlohmann::json json;         ///< the summary.json["fusion"] object
  std::vector<EpochReport> epoch_reports;  ///< one per measurement epoch (what filter.csv holds)
  std::string plot_title;      ///< a title for plots of this run (vinav/eval/report/fusion_plot.h)
  std::vector<StampedPose> fused_frames;   ///< what fused_frames.tum holds (camera frame for VO, body for fixes)
};

/// A message for a person (progress, notes); the CLI prints it on stderr. May be empty.
using RunNote = std::function<void(const std::string&)>;

/// Runs the filter over config.imu and either the config.poses fixes (vo == nullptr) or the given visual
/// measurements (camera frame: T_w_c when absolute, T_ref_cur when relative, as config.pipeline.fusion.coupling
/// says; stamps on the camera clock, shifted by td). The fixes are T_w_b already (identity T_b_c); the VO goes
/// through config.pipeline.calibration. config.skip_bad reaches the IMU and fix readers (counted in the json).
/// Throws InputError for bad files, std::invalid_argument for a bad config, std::runtime_error when the filter
/// loses positive definiteness (what was written until then stays on disk). vo_motions (optional): the VO's
/// relative motions (VoRunResult::relative_measurements) for the batch start when `vo` holds absolute poses (the
/// absolute coupling): differenced absolute poses would have their covariances summed, though they share the
/// keyframe chain's.
FusionRunSummary run_fusion(const RunConfig& config, const std::filesystem::path& out_dir,
                            const std::vector<PoseMeasurement>* vo = nullptr, const RunNote& note = {},
                            const std::vector<PoseMeasurement>* vo_motions = nullptr);

}  // namespace vinav

// `vinav run --smoother window|batch|both`: the Ceres graph smoothers over the same IMU log, measurements, start
// state and noise model as the filter, written into the run folder beside fused.tum.
//
//   window.tum      sliding window, the newest state after each keyframe and the SINS from it (causal)
//   window_lag.tum  sliding window, the states leaving it (fixed lag of N − 1 keyframes), blended at the IMU rate
//   batch.tum       full batch over the whole run (SPARSE_NORMAL_CHOLESKY), blended at the IMU rate
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vinav/eval/config/run_config.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/graph_options.h"

namespace vinav {


/// Runs the asked smoothers from x0 / P0 over the measurements (those given to the filter) and writes their files
/// into out_dir; returns summary.json["graph"]. filter_states (the filter's posterior at its epochs, sorted by t;
/// may be empty) start the batch's keyframes (run_batch). filter_weights (one per measurement, or empty): how the
/// filter applied each (1 as is, its Huber weight, 0 rejected); when the filter and the batch did not weigh the data
/// alike (weights below 1, or a robust loss in the graph), a second batch over the filter's data (those weights, no
/// loss of its own) writes batch_filter_data_covariance.csv, which `vinav compare`'s NEES takes: P_f − P_s assumes
/// the same data. Throws std::runtime_error when a solve is unusable or the problem is degenerate (the message says
/// which), std::invalid_argument for measurements the graph cannot take (absolute VO).
nlohmann::json run_graph_smoothers(const GraphRunOptions& options, const FusionOptions& filter,
                                   const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                                   const NavState& x0, const Mat15& P0, const std::vector<NavState>& filter_states,
                                   const std::vector<double>& filter_weights, const std::filesystem::path& out_dir,
                                   const std::function<void(const std::string&)>& say);

}  // namespace vinav

// Full batch smoother: every keyframe of the run in one Ceres problem (IMU preintegration, bias walk, prior, pose
// factors), solved by sparse Cholesky on SuiteSparse; the filter's batch check.
#pragma once

#include <string>
#include <vector>

#include "vinav/estimation/graph/keyframe_plan.h"

namespace vinav {

struct GraphCounts {
  int keyframes = 0, imu_factors = 0, absolute = 0, relative = 0;
  int skipped_status = 0, skipped_outside = 0, weighted_out = 0;
  /// The measurement counts of a plan and its keyframes.
  static GraphCounts of(const KeyframePlan& plan);
};

struct BatchOutput {
  bool ok = false;                 ///< solved and usable; otherwise `report.message` says why
  GraphSolveReport report;
  std::vector<NavState> keyframes;   ///< the solution at every keyframe
  /// With GraphOptions::keyframe_covariances: each keyframe's marginal covariance (vinav error state), or empty and
  /// covariance_message says why.
  std::vector<Mat15> covariances;
  std::string covariance_message;
  std::vector<StampedPose> body;     ///< T_w_b at the IMU rate through them (imu_rate_trajectory, blended)
  Vec3 gravity = Vec3::Zero();       ///< gravity in W (estimated with estimate_gravity_direction)
  /// td and its 1σ with estimate_td: report.td_s, report.td_sigma_s.
  GraphCounts counts;
};

/// Builds the batch graph of a plan into an empty graph and solves it, with options.repreintegration_passes
/// rebuilds at the solved states and biases (IMU factors preintegrated there). Returns the last solve's report.
/// start (optional, sorted by t): a keyframe with a state within 1 ms of its stamp starts from that state instead of
/// the IMU prediction from the previous keyframe (the filter's posterior at its epochs: with relative measurements
/// only, the prediction is dead reckoning over the whole run, far from the solution).
GraphSolveReport solve_batch_graph(FactorGraph& graph, const KeyframePlan& plan, const std::vector<ImuSample>& imu,
                                   const GraphOptions& options, const NavState& x0, const Mat15& P0,
                                   const std::vector<NavState>* start = nullptr);

/// Solves the run from x0 (prior N(x0, P0), the gauge) over the measurements and the IMU log, the keyframes started
/// from `start` where it has a state (solve_batch_graph), each measurement weighted by `weights` when given
/// (plan_keyframes). A degenerate plan (see plan_degeneracy) is reported, not solved. Throws std::invalid_argument for
/// invalid options.
BatchOutput run_batch(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                      const GraphOptions& options, const NavState& x0, const Mat15& P0,
                      const std::vector<NavState>* start = nullptr, const std::vector<double>* weights = nullptr);

}  // namespace vinav

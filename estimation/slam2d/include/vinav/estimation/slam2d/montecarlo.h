// Monte-Carlo study of 2-D EKF-SLAM / AFEKF-SLAM on the simulated world: N seeded runs (in parallel), errors at
// control points, RMSE and N-run average NEES over time with χ² bounds, landmark RMSE, association errors.
//
// Run r uses seed (seed + r) for its noise streams, so a run's result does not depend on the thread that ran it
// nor on N. Errors are estimate − truth (heading wrapped); the vehicle NEES is eᵀ P_vv⁻¹ e (3 dof) after the
// scan's update. The N-run average NEES lies in [χ²(0.025, 3N)/N, χ²(0.975, 3N)/N] with 95 % probability when
// the filter is consistent.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vinav/estimation/slam2d/ekf.h"
#include "vinav/estimation/slam2d/simulator.h"

namespace vinav::slam2d {

struct MonteCarloOptions {
  int runs = 50;                     ///< N
  std::uint64_t seed = 1;            ///< run r uses seed + r
  bool parallel = true;              ///< runs in parallel (TBB); results identical either way
  int trace_run = 0;                 ///< run whose full trajectory and map are kept for plots (-1: none)
  std::vector<Point2> control_points;  ///< evaluated at the true vehicle's closest approach, once per pass
  double window_s = 10.0;            ///< trailing-average window of the "inconsistent from" time [s]
  bool IsValid(std::string* error) const;
};

/// One run's association bookkeeping (ids are the simulator's truth).
struct AssociationCounts {
  long associated = 0;    ///< observations used in an update
  long wrong = 0;         ///< ... of which with a slot made from a different true landmark
  long added = 0;         ///< new landmarks
  long duplicates = 0;    ///< ... of which for a true landmark that already had a slot
  long discarded = 0;     ///< ambiguous (between the gates)
  void add(const AssociationCounts& o);
};

/// Per-run results (the per-scan series are at the scan steps of the true path, the same in every run).
struct RunResult {
  bool ok = true;
  std::string failure;                    ///< why the run stopped (ok = false)
  std::vector<double> ex, ey, ephi, nees; ///< per scan; nees NaN when P_vv is not positive definite
  std::vector<double> lambda;             ///< per scan (1 without update or fading)
  std::vector<Eigen::Vector2d> control_error;  ///< [pass · points + point]: estimate − truth at the closest step
  double landmark_sq_error = 0.0;         ///< Σ |l̂ − l|² over the slots at the end
  int landmark_slots = 0;
  double nis_sum = 0.0;                   ///< Σ NIS of the updates, and Σ of their dof
  long nis_dof = 0;
  AssociationCounts association;
  double wall_ms = 0.0;
};

/// The kept run, for plots: truth and estimate per step, vehicle covariance at the scans, the final map.
struct RunTrace {
  std::vector<Pose2> truth, estimate;         ///< [k] after step k, [0] = start
  std::vector<int> scan_steps;                ///< steps of the scans
  std::vector<Eigen::Matrix3d> pose_cov;      ///< P_vv after each scan
  std::vector<Point2> landmarks;              ///< final slots
  std::vector<Eigen::Matrix2d> landmark_cov;
  std::vector<int> landmark_origin;           ///< true id that created each slot
};

/// A control point evaluated in one pass.
struct ControlPointResult {
  int point = 0, pass = 0;        ///< 0-based
  Point2 position;                ///< the control point
  int step = 0;                   ///< closest step of the true path in this pass
  double distance = 0.0;          ///< |truth(step) − control point| [m]
  Pose2 truth;                    ///< true pose at that step
  Eigen::Vector2d mean_error = Eigen::Vector2d::Zero();      ///< mean over runs of estimate − truth
  Eigen::Vector2d mean_abs_error = Eigen::Vector2d::Zero();  ///< mean over runs of |estimate − truth| per axis
  double rms_error = 0.0;         ///< sqrt(mean |estimate − truth|²)
};

/// Consistency of one pass (or of the whole run).
struct ConsistencySummary {
  double mean_nees = 0.0;          ///< time average of the N-run average NEES
  double fraction_above = 0.0;     ///< fraction of scans with the N-run average above the upper bound
  double fraction_below = 0.0;     ///< ... below the lower bound
};

struct MonteCarloResult {
  int runs = 0, failed_runs = 0;
  std::vector<double> scan_t;      ///< [s]
  std::vector<int> scan_loop;      ///< pass of each scan
  std::vector<double> rmse_pos, rmse_phi, nees_mean, lambda_mean;  ///< per scan over the ok runs
  double nees_lower = 0.0, nees_upper = 0.0;  ///< 95 % bounds of the N-run average NEES (N = ok runs)
  ConsistencySummary overall;
  std::vector<ConsistencySummary> per_pass;
  /// The time from which the trailing window_s average of the N-run NEES stays above the upper bound until the
  /// end of the run (-1: it ends inside or below the bounds).
  double inconsistent_from_s = -1.0;
  double time_rmse_pos = 0.0, time_rmse_phi = 0.0;  ///< RMS over all scans and runs
  double final_rmse_pos = 0.0, final_rmse_phi = 0.0;  ///< at the last scan
  double landmark_rmse = 0.0;      ///< over all final slots of all ok runs
  double mean_nis_per_dof = 0.0;   ///< Σ NIS / Σ dof over all updates (1 when consistent)
  AssociationCounts association;   ///< summed over the ok runs
  std::vector<ControlPointResult> control_points;  ///< pass-major
  std::vector<RunResult> run_results;
  RunTrace trace;                  ///< of options.trace_run (empty when -1 or failed)
  double wall_s = 0.0;             ///< wall time of the whole study
  double cpu_run_ms_mean = 0.0;    ///< mean wall time of one run inside the study
};

/// Progress: called (serialised) after each finished run with (done, total).
using ProgressFn = std::function<void(int, int)>;

/// Runs the study. Throws std::invalid_argument on invalid options.
MonteCarloResult run_monte_carlo(const World& world, const SimOptions& sim, const FilterOptions& filter,
                                 const MonteCarloOptions& options, const ProgressFn& progress = {});

/// One run (used by run_monte_carlo; exposed for tests). trace may be null.
RunResult run_once(const World& world, const SimOptions& sim, const FilterOptions& filter, std::uint64_t seed,
                   const TruePath& path, const std::vector<std::vector<int>>& control_at_step, RunTrace* trace);

}  // namespace vinav::slam2d

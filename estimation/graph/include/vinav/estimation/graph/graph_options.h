// Options of the graph smoothers (batch and sliding window): noise model, keyframes, robust loss, solver.
#pragma once

#include <string>

#include "vinav/estimation/coupling.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/factor_graph.h"

namespace vinav {

struct GraphOptions {
  ImuNoiseParams imu;                  ///< densities and bias model (τ = 0: random walk, > 0: Gauss-Markov)
  double gyro_noise_scale = 1.0;       ///< × gyro white-noise density, as FilterOptions (EuRoC: 3)
  double accel_noise_scale = 1.0;      ///< × accel white-noise density, as FilterOptions (EuRoC: 10)
  SinsOptions sins;                    ///< discretisation and gravity: the same as the filter's
  CouplingOptions coupling;            ///< T_b_c, td; absolute poses must be in W (world_is_filter_world)
  double keyframe_period_s = 0.0;      ///< extra keyframes between measurements every this many s (0: none)
  double min_keyframe_gap_s = 0.012;   ///< a measurement closer than this to the previous keyframe reuses it
  double huber_probability = 0.99;     ///< Huber threshold on the pose factors: √χ²(6, p) σ (0: no robust loss)
  /// Estimate the direction of gravity in W (|g| fixed, SphereManifold): for a W that is not exactly level, as
  /// EuRoC's state_20hz frame (0.24° off, ../shared/data README). Batch only; the window keeps g fixed.
  bool estimate_gravity_direction = false;
  /// Estimate the camera-IMU offset td (t_imu = t_cam + td) from coupling.td_s: a scalar variable with prior
  /// N(coupling.td_s, td_sigma_s²), bounded to ± td_bound_s around it; keyframes stay at t_cam + coupling.td_s and the
  /// pose factors move to t_cam + td to first order (factors.h). Off: td is coupling.td_s, exactly as the filter.
  bool estimate_td = false;
  double td_sigma_s = 0.02;
  double td_bound_s = 0.1;
  /// Batch: after the solve, rebuild every IMU factor preintegrated at the solved biases and solve again, this many
  /// times (0: the first-order bias correction only). Why 1: with the Xsens initial bias σ (0.01 rad/s, 0.1 m/s²)
  /// the first-order correction leaves the batch over-confident in b_a (15-D NEES 117.7 against 16.4 with one pass,
  /// graph_nees_accuracy); accuracy does not move (graph_accuracy), the second solve takes 2-3 iterations.
  int repreintegration_passes = 1;
  /// Batch: also the marginal covariance of every keyframe (BatchOutput::covariances; keyframe_covariance.h).
  bool keyframe_covariances = false;
  ImuJacobians imu_jacobians = ImuJacobians::Analytic;  ///< of the IMU factors (factors.h)
  int min_absolute_measurements = 2;   ///< fewer (and no relative ones): reported as degenerate, not solved
  GraphSolverOptions solver;
  bool IsValid(std::string* error) const;
  /// The process noise of the filter with the same scales (ProcessNoise::from).
  ProcessNoise noise() const { return ProcessNoise::from(imu, gyro_noise_scale, accel_noise_scale); }
  /// The SINS with the IMU model's bias τ, as the filter integrates (with_bias_model).
  SinsOptions bias_sins() const { return with_bias_model(sins, imu); }
  /// The Huber threshold in σ of the whitened 6-D residual (0 when off).
  double huber_sigma() const;
};

/// The graph's options for a filter's model: the same IMU noise and scales (q_scale folded into both), SINS and
/// coupling (T_b_c, td), and robust loss (none when the filter's robust mode is off, else Huber at its
/// huber_probability), so that filter and graph solve the same problem.
GraphOptions graph_options_for(const FusionOptions& filter);

}  // namespace vinav

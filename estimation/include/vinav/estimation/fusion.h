// The loose-coupling driver: IMU samples and pose measurements (sorted) through the filter, each measurement
// applied at its own stamp (IMU interpolated), zero-velocity updates on standstill, the ground-vehicle motion
// constraint; in-memory, no files.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "vinav/estimation/alignment.h"
#include "vinav/estimation/coupling.h"
#include "vinav/estimation/filter.h"
#include "vinav/sensors/state_csv.h"

namespace vinav {

struct FusionOptions {
  FilterOptions filter;
  CouplingOptions coupling;
  bool zupt = false;                 ///< zero-velocity updates while the IMU detects standstill
  double zupt_sigma_mps = 0.01;      ///< σ of the zero-velocity pseudo-measurement per axis
  double zupt_period_s = 0.1;        ///< at most one zero-velocity update per period
  StandstillOptions standstill;      ///< the detector of the zero-velocity updates
  /// A wheeled robot on a floor: no sideways or vertical body velocity (ground_vehicle_measurement), applied once
  /// per period whatever the camera does. Off by default: a hand-held camera (fr1_xyz) does not obey it.
  bool ground_vehicle = false;
  double ground_vehicle_sigma_mps = 0.02;  ///< σ of each of the two zero components (slip, bumps, jitter)
  double ground_vehicle_period_s = 0.1;    ///< one constraint update per period
  bool record_imu_rate = true;       ///< keep the body pose after every IMU sample (fused.tum)
  bool record_covariance = false;    ///< keep the 15×15 posterior of every epoch (NEES studies)
  bool smooth = false;               ///< also run the RTS smoother (absolute coupling only): smoothed_body, ...
  bool IsValid(std::string* error) const;
};

struct FusionCounts {
  int imu_samples = 0, epochs = 0, applied = 0, huber_weighted = 0, rejected = 0, coasting = 0, zupts = 0;
  int ground_vehicle_updates = 0;  ///< motion-constraint updates (FusionOptions::ground_vehicle)
  int skipped_measurements = 0;  ///< outside the IMU span or before the start
};

struct FusionOutput {
  std::vector<StampedPose> body;           ///< T_w_b after every IMU sample (posterior at measurement stamps)
  std::vector<EpochReport> epochs;         ///< every measurement epoch (visual or fix) in order
  std::vector<NavState> epoch_states;      ///< the state right after each epoch
  std::vector<Timestamp> epoch_camera_t;   ///< the measurement's camera stamp (t_cur) for each epoch
  std::vector<Mat15> epoch_covariances;    ///< the 15-state posterior of each epoch (only with record_covariance)
  std::vector<EpochReport> zupt_epochs;    ///< zero-velocity updates, kept apart
  std::vector<StampedPose> smoothed_body;  ///< with FusionOptions::smooth: body after the RTS smoother (same stamps)
  std::vector<NavState> smoothed_epoch_states;  ///< ... and the smoothed state at each epoch (same order as epochs)
  FusionCounts counts;
  int reanchors = 0;
  double cpu_seconds = 0.0;                ///< time spent in the filter (no I/O)
};

/// Told as the run goes, so that a caller can write its results while they come (a run that stops keeps them).
/// Each may be empty.
struct FusionObserver {
  std::function<void(Timestamp)> progress;            ///< about once per second of data
  std::function<void(const StampedPose&)> body_pose;  ///< T_w_b at the start and after every IMU sample
  /// After each measurement epoch: its report, the state right after it and the measurement's camera stamp.
  std::function<void(const EpochReport&, const NavState&, Timestamp t_cam)> epoch;
};

/// Runs from x0 (x0.t inside the IMU span; samples before it are skipped) over the IMU log. Measurements must be
/// sorted by t_cur; each is applied at t_cur + td. progress(t) is called about once per second of data (may be null).
/// Throws std::runtime_error when the covariance loses positive definiteness (with the epoch's stamp).
FusionOutput run_loose_fusion(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                              const FusionOptions& options, const NavState& x0, const Mat15& P0,
                              const std::function<void(Timestamp)>& progress = {});
/// The same, telling the observer as it goes.
FusionOutput run_loose_fusion(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& measurements,
                              const FusionOptions& options, const NavState& x0, const Mat15& P0,
                              const FusionObserver& observer);

/// The default initial covariance: σ_p, σ_v, σ_att (rad) per axis, bias sigmas from the IMU parameters.
Mat15 initial_covariance(double sigma_p, double sigma_v, double sigma_att, const ImuNoiseParams& imu);
/// A reference start's motion: v, b_g and b_a of *x0 from the state row nearest to x0->t within max_dt_ns (e.g.
/// EuRoC's state_20hz.csv, `vinav run --init-state`); false, *x0 untouched, when no row is that close.
bool take_velocity_and_biases(const std::vector<StateRecord>& states, Timestamp max_dt_ns, NavState* x0);
/// Relative and offset coupling on visual odometry: the filter's world is the one it starts in, so its position and heading at
/// the start are exact by definition (the gauge; nothing observes them later) and only the tilt is uncertain. Sets
/// P0's position block and the world-heading part of its (local-frame) attitude block to (1e-4)², keeping the tilt.
/// Without it the first motions also move the start pose: the run is shifted against its own start and the
/// heading the first frames fix is lost (README "Visual odometry fused with the IMU": 5-seed polygon figures).
void fix_start_gauge(const Quat& q_w_b, Mat15* P0);

}  // namespace vinav

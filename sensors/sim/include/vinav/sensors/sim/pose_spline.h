// A smoothing spline through sampled poses (e.g. motion capture), whose derivatives give angular rate and
// specific force: the trajectory behind `vinav simulate imu`.
//
// Position: a uniform B-spline of degree 5 (C4) fitted by least squares to the positions, with a small penalty
// on the third differences of the control points (keeps gaps and the ends well posed).
// Orientation: the same B-spline fitted to the four quaternion components (signs made continuous first), then
// normalised, q(t) = s(t)/|s(t)|: a smooth curve on SO(3) for any amount of rotation, with exact derivatives
// ω = 2·vec(q̄ ⊗ q̇), α = 2·vec(q̄ ⊗ q̈) (body frame). The knot spacing is the smoothing parameter: it sets the
// bandwidth of the fit (about 1/(2·spacing) Hz); see the README for how the default was chosen.
#pragma once

#include <vector>

#include "vinav/sensors/sim/trajectory.h"
#include "vinav/sensors/types.h"

namespace vinav::sim {

struct PoseSplineOptions {
  int degree = 5;                  ///< B-spline degree, 3..7 (5: continuous jerk, so smooth specific force)
  double knot_spacing_s = 0.08;    ///< smoothing: larger = smoother (chosen on fr1_xyz's accelerometer)
  double smoothing_weight = 1e-3;  ///< weight of the squared third difference of the control points
  bool IsValid(std::string* error) const;
};

/// The fitted spline; Evaluate(t) takes t in seconds from t0().
class PoseSpline : public Trajectory {
 public:
  /// poses: T_w_x at strictly increasing stamps, at least degree + 2 of them. Throws std::invalid_argument with a
  /// reason on invalid options, too few or unsorted poses, or a fit that is not well posed.
  PoseSpline(const std::vector<StampedPose>& poses, const PoseSplineOptions& options);
  double duration() const override { return duration_; }
  KinematicState Evaluate(double t) const override;
  Timestamp t0() const { return t0_; }
  /// Fit residuals over the input poses (RMS), m and rad.
  double rms_position_residual() const { return rms_pos_; }
  double rms_rotation_residual() const { return rms_rot_; }

 private:
  // Value and derivatives 0..2 of the spline with control points ctrl at t.
  template <int D>
  void eval(const Eigen::Matrix<double, D, Eigen::Dynamic>& ctrl, double t, Eigen::Matrix<double, D, 1>* d0,
            Eigen::Matrix<double, D, 1>* d1, Eigen::Matrix<double, D, 1>* d2) const;
  int degree_ = 5;
  double spacing_ = 0.1, duration_ = 0;
  int segments_ = 0;
  Timestamp t0_ = 0;
  Eigen::MatrixXd blend_;  ///< (p+1)x(p+1): weight of control point i+j at local u is Σ_k blend_(j,k) u^k
  Eigen::Matrix<double, 3, Eigen::Dynamic> ctrl_p_;
  Eigen::Matrix<double, 4, Eigen::Dynamic> ctrl_q_;
  double rms_pos_ = 0, rms_rot_ = 0;
};

}  // namespace vinav::sim

namespace vinav::sim {

/// How well a trajectory's specific force explains a measured accelerometer (e.g. the Kinect's, TUM
/// accelerometer.txt) after the best constant rotation and bias: m ≈ R_s_x · R_w_xᵀ(a_w − g_w) + b, fitted in
/// closed form (the kernel's rigid fit, vinav/sensors/rigid_fit.h), at the time offset (grid search) that fits best.
struct AccelerometerFit {
  int samples = 0;                 ///< measurements inside the trajectory's time span
  Mat3 R_s_x = Mat3::Identity();   ///< sensor frame from the trajectory frame
  Vec3 bias = Vec3::Zero();        ///< m/s²
  double time_offset_s = 0;        ///< best t_accel − t_traj
  double rms = 0;                  ///< RMS (3-D norm) of the residual, m/s²
  double rms_gravity_only = 0;     ///< the same fit with a_w = 0 (orientation alone): what the motion adds
  double rms_about_mean = 0;       ///< RMS of the measurements about their mean: the signal to explain
};


/// Throws std::invalid_argument when fewer than 10 measurements fall inside the trajectory.
/// t0: stamp of trajectory time 0; max_offset_s/step_s: the time-offset grid (0 = no search); window_s > 0
/// compares both signals after a centred moving average of that length (the band motion capture resolves).
AccelerometerFit fit_accelerometer(const Trajectory& trajectory, Timestamp t0,
                                   const std::vector<std::pair<Timestamp, Vec3>>& accel, double gravity_mps2,
                                   double max_offset_s = 0.1, double step_s = 0.005, double window_s = 0.0);

}  // namespace vinav::sim

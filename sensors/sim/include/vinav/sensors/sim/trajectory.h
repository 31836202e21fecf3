// Simulated trajectories with exact derivatives: the kinematic-state interface every simulated sensor samples,
// a planar wheeled robot driving a C2 spline through waypoints, and a rigid attachment (e.g. the camera on the body).
//
// Time is true time in seconds from the trajectory start (the camera clock of a simulated data set).
// Frames: W world (gravity along −z), B the moving body. Body of the robot: x forward, y left, z up.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "vinav/sensors/geometry.h"

namespace vinav::sim {

/// State of a moving frame B in W at one instant, with exact time derivatives.
struct KinematicState {
  Quat q_w_b = Quat::Identity();       ///< orientation R_w_b
  Vec3 p_w = Vec3::Zero();             ///< position of B in W, m
  Vec3 v_w = Vec3::Zero();             ///< velocity of B in W, m/s
  Vec3 a_w = Vec3::Zero();             ///< acceleration of B in W, m/s² (gravity not included)
  Vec3 omega_b = Vec3::Zero();         ///< angular rate of B w.r.t. W, in B, rad/s (q̇ = ½ q ⊗ [0, ω])
  Vec3 alpha_b = Vec3::Zero();         ///< angular acceleration dω_b/dt, in B, rad/s²
  Pose pose() const { return Pose(q_w_b, p_w); }
};

/// A trajectory that can be evaluated at any time in [0, duration()] with exact derivatives.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual double duration() const = 0;
  /// State at t (seconds from the start); t outside [0, duration()] is clamped.
  virtual KinematicState Evaluate(double t) const = 0;
};

/// A C2 cubic spline in time through 2-D points (clamped ends, or periodic when closed), with exact
/// derivatives up to the third. Knot times come from the chord lengths at a nominal speed.
class PlanarSpline {
 public:
  /// points: at least 2 distinct consecutive points; closed: the curve returns to points[0] (a duplicate last
  /// point equal to the first is dropped). Throws std::invalid_argument on degenerate input.
  PlanarSpline(std::vector<Eigen::Vector2d> points, bool closed, double speed_mps);
  double period() const { return knots_.back(); }  ///< time of one pass, s
  bool closed() const { return closed_; }
  /// Position and its first three time derivatives at t in [0, period()].
  void Evaluate(double t, Eigen::Vector2d* p, Eigen::Vector2d* v, Eigen::Vector2d* a, Eigen::Vector2d* j) const;
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const std::vector<double>& knots() const { return knots_; }

 private:
  std::vector<Eigen::Vector2d> points_;  ///< interpolated points (closed: without the repeated first)
  std::vector<double> knots_;            ///< knot times, knots_[0] = 0; closed: one more than points_
  std::vector<Eigen::Matrix<double, 2, 4>> coeffs_;  ///< per segment p(s) = c0 + c1 s + c2 s² + c3 s³, s ∈ [0,1]
  bool closed_ = false;
};

/// A planar wheeled robot following a path, heading along the velocity, with small smooth pitch/roll jitter.
struct RobotPathOptions {
  double speed_mps = 0.25;            ///< nominal speed along the path (the paper: 0.2-0.3 m/s)
  double body_height_m = 0.30;        ///< height of B (the IMU) above the floor z = 0
  bool closed = false;                ///< loop back to the first waypoint (periodic spline)
  double duration_s = 0.0;            ///< 0: one pass; > 0: that long (closed paths repeat, open ones must fit)
  double roll_amplitude_rad = 0.006;  ///< amplitude of each of the two roll sinusoids (0.35°)
  double pitch_amplitude_rad = 0.008; ///< amplitude of each of the two pitch sinusoids (0.46°)
  double jitter_freq1_hz = 0.37;      ///< slow jitter component (floor unevenness)
  double jitter_freq2_hz = 1.9;       ///< fast jitter component (wheel vibration)
  std::uint64_t jitter_seed = 1;      ///< draws the jitter phases
  bool IsValid(std::string* error) const;
};

/// The robot trajectory: body B at the spline point, yaw = heading of the velocity, R_w_b = Rz(ψ) Ry(θ) Rx(φ).
class RobotTrajectory : public Trajectory {
 public:
  /// Throws std::invalid_argument when the options are invalid, the spline is degenerate, the open path is
  /// shorter than the requested duration, or the speed along the spline gets close to zero (heading undefined).
  RobotTrajectory(const std::vector<Eigen::Vector2d>& waypoints, const RobotPathOptions& options);
  double duration() const override { return duration_; }
  KinematicState Evaluate(double t) const override;
  const PlanarSpline& spline() const { return spline_; }
  double min_speed() const { return min_speed_; }
  double max_speed() const { return max_speed_; }

 private:
  PlanarSpline spline_;
  RobotPathOptions options_;
  double duration_ = 0;
  double phase_[4] = {0, 0, 0, 0};
  double min_speed_ = 0, max_speed_ = 0;
};

/// A frame X rigidly attached to a moving body B by T_b_x (e.g. the camera, T_b_c): exact state of X.
KinematicState attach(const KinematicState& body, const Pose& T_b_x);

/// The same, as a trajectory (holds a reference: the base trajectory must outlive it).
class AttachedTrajectory : public Trajectory {
 public:
  AttachedTrajectory(const Trajectory& base, const Pose& T_b_x) : base_(base), T_b_x_(T_b_x) {}
  double duration() const override { return base_.duration(); }
  KinematicState Evaluate(double t) const override { return attach(base_.Evaluate(t), T_b_x_); }

 private:
  const Trajectory& base_;
  Pose T_b_x_;
};

/// The paper's scenario waypoints (true_x, true_y columns of paper_tables/<name>_control_points.csv), or a
/// waypoint file: CSV/whitespace "x,y" per line, '#' comments, an optional non-numeric header line.
/// Throws vinav::InputError naming file and line.
std::vector<Eigen::Vector2d> read_waypoints(const std::filesystem::path& path);

/// The paper's true waypoints (columns true_x, true_y of ../shared/data/paper_tables/<name>_control_points.csv,
/// Tables 5, 7 and 9, copied here so a fresh clone needs no data): "line", "ellipse" (a loop back to (0, 0))
/// or "polygon" (clockwise loop, first = last). Throws std::invalid_argument for another name.
std::vector<Eigen::Vector2d> paper_waypoints(const std::string& scenario);
/// True for the paper scenarios that return to their start (ellipse, polygon).
bool paper_scenario_closed(const std::string& scenario);

/// The default camera mounting on the robot: optical frame looking forward (z = body x, x = −body y,
/// y = −body z), lens at (0.10, 0, 0.20) m from the IMU.
Pose default_T_b_c();

}  // namespace vinav::sim

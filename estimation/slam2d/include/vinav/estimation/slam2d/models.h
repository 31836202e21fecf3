// 2-D EKF-SLAM models of Bailey & Nieto's simulator (ekfslam_v1.0): bicycle vehicle, range-bearing sensor,
// waypoint steering and landmark initialisation, each with its Jacobians.
//
// Conventions (as in ../shared/data/bailey_slam/README.md, "Models (restated)"):
//   vehicle pose x = (x, y, φ): rear-axle position in the world frame [m], heading [rad] from the world x axis;
//   control u = (V, G): speed [m/s] and front-wheel steering angle [rad] relative to the body;
//   observation z = (r, b): range [m] and bearing [rad] relative to the heading, from the reference point.
// The state error is additive for every component, the heading difference taken through wrap_angle.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

namespace vinav::slam2d {

using Pose2 = Eigen::Vector3d;     ///< (x [m], y [m], φ [rad]) in the world frame
using Point2 = Eigen::Vector2d;    ///< landmark position in the world frame [m]
using RangeBearing = Eigen::Vector2d;  ///< (r [m], b [rad])

/// The simulator's wrap: remainder modulo 2π into [0, 2π) (MATLAB mod), then minus 2π if above π; in (-π, π].
double wrap_angle(double a);

/// Vehicle and steering constants (defaults: configfile.m of ekfslam_v1.0, params.yaml).
struct VehicleParams {
  double speed = 3.0;                            ///< commanded forward speed V [m/s]
  double max_steer = 30.0 * 3.14159265358979323846 / 180.0;   ///< MAXG: |G| <= max_steer [rad]
  double steer_rate = 20.0 * 3.14159265358979323846 / 180.0;  ///< RATEG: max steering rate [rad/s]
  double wheelbase = 4.0;                        ///< WHEELBASE B [m]
  double dt = 0.025;                             ///< DT_CONTROLS: control / prediction step [s]
  double at_waypoint = 1.0;                      ///< AT_WAYPOINT: switch waypoint when closer than this [m]
  bool IsValid(std::string* error) const;
};

/// One step of the kinematic bicycle (reference point at the rear axle):
///   x' = x + V dt cos(φ + G),  y' = y + V dt sin(φ + G),  φ' = wrap(φ + V dt sin(G) / B).
/// Optional Jacobians with respect to the pose (Fx) and to the control (V, G) (Fu).
Pose2 predict_vehicle(const Pose2& x, double v, double g, double wheelbase, double dt,
                      Eigen::Matrix3d* Fx = nullptr, Eigen::Matrix<double, 3, 2>* Fu = nullptr);

/// Range and bearing of a landmark: z = (|d|, atan2(dy, dx) − φ), bearing NOT wrapped (as the simulator
/// generates it; innovations are wrapped). Optional Jacobians with respect to the pose (Hv) and landmark (Hl).
/// Requires the landmark not to coincide with the vehicle (d > 0).
RangeBearing observe_landmark(const Pose2& x, const Point2& landmark, Eigen::Matrix<double, 2, 3>* Hv = nullptr,
                              Eigen::Matrix2d* Hl = nullptr);

/// Landmark from an observation: l = (x + r cos(φ + b), y + r sin(φ + b)), with Jacobians with respect to the
/// pose (Gv) and to the observation (Gz).
Point2 landmark_from_observation(const Pose2& x, const RangeBearing& z, Eigen::Matrix<double, 2, 3>* Gv = nullptr,
                                 Eigen::Matrix2d* Gz = nullptr);

/// The sensor footprint: |dx| < R and |dy| < R, strictly in the front half-plane (dx cos φ + dy sin φ > 0)
/// and d² < R² (all strict), R = max_range.
bool landmark_visible(const Pose2& x, const Point2& landmark, double max_range);

/// The simulator's waypoint steering controller, driven by the TRUE pose. Owns the current waypoint index, the
/// remaining loops and the steering angle G. See README "Steering controller".
class WaypointSteering {
 public:
  /// waypoints must be non-empty; loops >= 1 passes through the list (NUMBER_LOOPS).
  WaypointSteering(const VehicleParams& params, int loops);

  /// Updates G for one control step from the true pose. Returns false once the last waypoint of the last loop
  /// has been reached: G then keeps its value, the vehicle makes this one last step and the run ends.
  template <typename Waypoints>
  bool step(const Pose2& x_true, const Waypoints& waypoints);

  double steering() const { return g_; }
  int waypoint_index() const { return index_; }  ///< 0-based index of the current target
  int loop() const { return loop_; }             ///< 0-based pass through the waypoint list
  /// True on the step in which the controller switched to a new waypoint (or finished).
  bool switched() const { return switched_; }

 private:
  VehicleParams params_;
  int loops_;
  int index_ = 0;
  int loop_ = 0;
  double g_ = 0.0;
  bool switched_ = false;
};

template <typename Waypoints>
bool WaypointSteering::step(const Pose2& x, const Waypoints& waypoints) {
  switched_ = false;
  const int count = static_cast<int>(waypoints.size());
  Point2 wp = waypoints[index_];
  const double d2 = (wp - x.head<2>()).squaredNorm();
  if (d2 < params_.at_waypoint * params_.at_waypoint) {
    switched_ = true;
    ++index_;
    if (index_ >= count) {
      if (loop_ + 1 >= loops_) return false;  // G unchanged; one last step
      ++loop_;
      index_ = 0;
      return true;  // the simulator returns before steering on this step, G unchanged
    }
    wp = waypoints[index_];
  }
  double dg = wrap_angle(std::atan2(wp.y() - x.y(), wp.x() - x.x()) - x.z() - g_);
  const double max_delta = params_.steer_rate * params_.dt;
  if (std::abs(dg) > max_delta) dg = (dg > 0.0 ? 1.0 : -1.0) * max_delta;
  g_ += dg;
  if (std::abs(g_) > params_.max_steer) g_ = (g_ > 0.0 ? 1.0 : -1.0) * params_.max_steer;
  return true;
}

}  // namespace vinav::slam2d

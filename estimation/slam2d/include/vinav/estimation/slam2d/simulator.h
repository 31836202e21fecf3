// 2-D SLAM world simulator (port of Bailey & Nieto's ekfslam_v1.0 main loop): the true vehicle steers through
// the waypoints with noise-free controls; the filter receives noisy controls every step and a noisy range-bearing
// scan of the landmarks in the front half-plane within range every DT_OBSERVE.
//
// Deterministic per seed: one std::mt19937 per noise stream (controls, sensor), both seeded from (seed, stream).
// The true path does not depend on the seed or on the noise switches.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "vinav/estimation/slam2d/models.h"

namespace vinav::slam2d {

/// The map: landmarks and waypoints in the world frame. The vehicle starts at (0, 0, 0).
struct World {
  std::vector<Point2> landmarks;  ///< row k = landmark id k (0-based)
  std::vector<Point2> waypoints;  ///< in driving order; the start is not in the list
  bool IsValid(std::string* error) const;
};

/// Simulation options (defaults: configfile.m of ekfslam_v1.0, ../shared/data/bailey_slam/params.yaml).
struct SimOptions {
  VehicleParams vehicle;                  ///< speed, steering limits, wheelbase, control dt, waypoint radius
  double max_range = 30.0;                ///< MAX_RANGE [m]
  double dt_observe = 0.2;                ///< DT_OBSERVE [s]; the float accumulation makes it every 9th step
  double sigma_v = 0.3;                   ///< speed noise std dev [m/s]
  double sigma_g = 3.0 * 3.14159265358979323846 / 180.0;  ///< steering noise std dev [rad]
  double sigma_r = 0.1;                   ///< range noise std dev [m]
  double sigma_b = 1.0 * 3.14159265358979323846 / 180.0;  ///< bearing noise std dev [rad]
  bool control_noise = true;              ///< SWITCH_CONTROL_NOISE: the filter gets V, G plus noise
  bool sensor_noise = true;               ///< SWITCH_SENSOR_NOISE: ranges and bearings get noise
  int loops = 1;                          ///< NUMBER_LOOPS: passes through the waypoint list
  bool IsValid(std::string* error) const;
  /// Control noise covariance diag(σV², σG²) and observation noise covariance diag(σr², σb²).
  Eigen::Matrix2d Q() const;
  Eigen::Matrix2d R() const;
};

/// One observation of a scan, with the id of the landmark that produced it (truth; the filter uses it only
/// with known association).
struct Observation {
  RangeBearing z;
  int landmark_id = -1;
};

/// What one control step produces.
struct SimStep {
  int step = 0;              ///< 1-based control step index
  double t = 0.0;            ///< step · dt [s]
  Pose2 truth;               ///< true pose after the step
  double v_true = 0.0, g_true = 0.0;    ///< noise-free controls used for the true step
  double v_noisy = 0.0, g_noisy = 0.0;  ///< what the filter receives
  int loop = 0;              ///< 0-based pass through the waypoints at this step
  bool scan = false;         ///< a scan is taken at this step (from the true pose after the step)
  std::vector<Observation> observations;  ///< the scan, in landmark id order (empty when !scan)
};

/// Steps the simulated world. Not thread-safe; one instance per Monte-Carlo run.
class Simulator {
 public:
  /// Throws std::invalid_argument when world or options are invalid.
  Simulator(World world, SimOptions options, std::uint64_t seed);

  /// Advances one control step; returns false (out untouched) once the run has ended.
  bool next(SimStep* out);

  const World& world() const { return world_; }
  const SimOptions& options() const { return options_; }
  const Pose2& truth() const { return x_true_; }

 private:
  World world_;
  SimOptions options_;
  WaypointSteering steering_;
  std::mt19937 control_rng_, sensor_rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Pose2 x_true_ = Pose2::Zero();
  double dtsum_ = 0.0;
  int step_ = 0;
  bool done_ = false;
};

/// The noise-free true path: poses after each step (index 0 = the start) and the loop of each step; the same
/// in every run. Used to find the step at which the vehicle is closest to a point.
struct TruePath {
  std::vector<Pose2> poses;   ///< poses[k] after step k; poses[0] = start
  std::vector<int> loop;      ///< loop[k] of step k (loop[0] = 0)
  std::vector<char> scan;     ///< scan[k] = 1 if a scan is taken at step k
};
TruePath simulate_true_path(const World& world, const SimOptions& options);

/// Step (>= 1) of the true path closest to p within pass `loop` (0-based), and that distance.
struct ClosestApproach {
  int step = -1;
  double distance = 0.0;
};
ClosestApproach closest_approach(const TruePath& path, const Point2& p, int loop);

}  // namespace vinav::slam2d

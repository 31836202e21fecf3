// Initialisation on the IMU alone: standstill detection and static coarse alignment (roll, pitch, gyro bias).
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "vinav/estimation/sins.h"
#include "vinav/sensors/gravity.h"
#include "vinav/sensors/types.h"

namespace vinav {

struct StandstillOptions {
  double window_s = 0.5;            ///< length of the sliding window
  double gyro_std_max = 0.01;       ///< rad/s, per-axis standard deviation over the window
  double accel_std_max = 0.08;      ///< m/s², per-axis standard deviation over the window
  double gravity_tolerance = 0.5;   ///< m/s², | |mean f| − g | must be below this
  double gravity_mps2 = kStandardGravity;  ///< the same constant as the simulator and the SINS
  bool IsValid(std::string* error) const;
};

/// Sliding-window standstill detector: push samples in order; static() when the full window is quiet.
/// The window buffer is allocated once (capacity from window_s and rate_hz); push() never allocates.
class StandstillDetector {
 public:
  StandstillDetector(StandstillOptions options, double rate_hz);
  void push(const ImuSample& s);
  bool is_static() const;
  Eigen::Vector3d mean_gyro() const;
  Eigen::Vector3d mean_accel() const;
  void clear();

 private:
  StandstillOptions options_;
  std::vector<ImuSample> ring_;
  int head_ = 0, count_ = 0;
  Eigen::Matrix<double, 6, 1> sum_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> sum_sq_ = Eigen::Matrix<double, 6, 1>::Zero();
};

struct AlignmentOptions {
  StandstillOptions standstill;
  double min_static_s = 1.0;   ///< the static window must last at least this long
  double search_s = 30.0;      ///< look for it within this span from the start of the log
  double yaw_rad = 0.0;        ///< heading is unobservable from a static IMU: taken as given
  bool IsValid(std::string* error) const;
};

struct AlignmentResult {
  bool ok = false;
  std::string reason;        ///< why not, when !ok
  Timestamp t_begin = 0, t_end = 0;  ///< the static window used
  int samples = 0;
  Quat q_w_b = Quat::Identity();     ///< roll/pitch from the mean specific force, yaw = options.yaw_rad
  Vec3 gyro_bias = Vec3::Zero();     ///< mean angular rate over the window (Earth rate not removed)
  Vec3 mean_accel = Vec3::Zero();
};

/// Finds the first static window (detected automatically) and aligns on it.
AlignmentResult static_coarse_alignment(const std::vector<ImuSample>& imu, const AlignmentOptions& options,
                                        double rate_hz);
/// Attitude with the body's mean specific force f_b pointing up (+z of W) and the given yaw (ZYX).
Quat attitude_from_specific_force(const Vec3& f_b, double yaw_rad);

/// The span of the first samples a moving start is levelled from (start_from_imu); the live pipeline waits for it.
constexpr Timestamp kLevellingSpanNs = 500'000'000;

/// The filter's start from the IMU alone (with visual odometry, before any fix): the state and the σ of P0.
struct ImuStart {
  NavState x0;                 ///< at rest at the origin unless the caller sets more
  double sigma_p = 0.01;       ///< m per axis
  double sigma_v = 0.3;        ///< m/s per axis (0.01 after a static window: the body was at rest)
  double sigma_att = 2.0 * M_PI / 180.0;  ///< rad per axis (5° when levelled from a moving body's mean force)
  std::string kind;            ///< "static" | "level-from-mean-accel"
};

/// At the end of the static window when `align` found one (its attitude and gyro bias); else levelled from the
/// mean specific force of the first 0.5 s of `imu`, just before the first measurement's stamp on the IMU clock
/// (`first_measurement_t`, when there is one: so that measurement is applied at the start) or at the log's start.
/// x0.t lies inside [imu.front().t, imu.back().t − 1]. Offline runs and the live pipeline start alike through it.
/// `imu` must hold at least two samples.
ImuStart start_from_imu(const std::vector<ImuSample>& imu, const AlignmentResult& align,
                        std::optional<Timestamp> first_measurement_t);

}  // namespace vinav

// Measurement types shared by every vinav library (DESIGN.md "Contracts").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace vinav {

/// Nanoseconds. TUM seconds are parsed to ns exactly (see time.h).
using Timestamp = std::int64_t;

/// One IMU sample in the body (IMU) frame B.
struct ImuSample {
  Timestamp t = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< angular rate, rad/s
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< specific force, m/s^2 (+9.81 up when level)
};

/// A time-stamped pose T_a_b (b in a): p is the position of b in a, q its orientation.
struct StampedPose {
  Timestamp t = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

/// The navigation state of the body B in the world W: a row of the 17-column state CSV (state_csv.h) and the
/// fields of the estimators' nominal state (estimation's NavState adds the error-state operations to these).
struct StateRecord {
  Timestamp t = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< R_w_b (Hamilton; the CSV stores w first)
  Eigen::Vector3d v = Eigen::Vector3d::Zero();             ///< m/s in W
  Eigen::Vector3d p = Eigen::Vector3d::Zero();             ///< m in W
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();            ///< gyro bias, rad/s
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();            ///< accel bias, m/s²
};

/// An associated colour/depth pair. The images are decoded by the front end (vinav/frontend/rgbd_images.h:
/// load_rgb, load_depth), so that this contract and every library below the front end need no image codec.
struct RgbdFrame {
  Timestamp t_rgb = 0, t_depth = 0;
  std::filesystem::path rgb_path, depth_path;
  double depth_scale = 5000.0;  ///< raw depth units per metre (TUM: 5000)
  int expected_width = 640, expected_height = 480;
};

/// What the front end hands the back end: T_ref_cur (camera cur in camera ref), or T_w_c when t_ref == t_cur.
struct PoseMeasurement {
  Timestamp t_ref = 0, t_cur = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity();  ///< of [dp; dtheta]
  /// The part of cov that is this measurement's own error, independent from one frame to the next (visual odometry:
  /// the frame-to-keyframe error without the keyframe's point share); cov − cov_own is shared with the frames around
  /// it (the keyframes' errors). None when not known (pose fixes, files): the offset coupling then takes all of cov
  /// as the measurement's own.
  std::optional<Eigen::Matrix<double, 6, 6>> cov_own;
  /// Covariance of the motion from the last good frame before this one (of the same VO world) to this one, what the
  /// two share cancelled (KeyframeChain::relative_covariance): with cov_own, how much the shared error moved between
  /// them (the offset coupling's random walk). None when not known: the offset coupling then keeps the offset as it
  /// is between those frames.
  std::optional<Eigen::Matrix<double, 6, 6>> cov_motion;
  int matches = 0, inliers = 0;
  enum class Status { Ok, TooFewMatches, TooFewInliers, Degenerate, NoDepth, ImageError };
  Status status = Status::Ok;
  std::string reason;  ///< empty when Ok
  /// The first pose of a new VO segment (tracking was lost and restarted): not tied to the poses before it, so an
  /// absolute coupling re-anchors here and no motion is taken across it.
  bool new_segment = false;
  bool ok() const { return status == Status::Ok; }
  bool is_absolute() const { return t_ref == t_cur; }
};

/// Short lower-case name of a status ("ok", "too_few_matches", ...), as written to frames.csv.
const char* to_string(PoseMeasurement::Status status);

}  // namespace vinav

// Pinhole camera with Brown-Conrady (OpenCV/TUM k1 k2 p1 p2 k3) distortion and depth parameters.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

namespace vinav {

/// Intrinsics of a registered RGB-D camera. Filled from config/cameras/*.yaml by eval's loader.
struct CameraModel {
  std::string name = "kinect_v1_default";
  int width = 640, height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  ///< k1 k2 p1 p2 k3 (OpenCV order)
  double depth_scale = 5000.0;                      ///< raw depth units per metre
  double depth_min = 0.5, depth_max = 4.5;          ///< valid depth range, m
  double depth_sigma_coeff = 1.425e-3;              ///< σz = coeff · z² (Khoshelham & Elberink 2012)
  /// σ of a disparity error every pixel of one depth frame shares, δ(1/z) = b0 + b1·x + b2·y with x = (u − cx)/fx,
  /// y = (v − cy)/fy, 1/m: [offset, x tilt, y tilt]; each frame draws its own b. 0 = the depth's errors are the
  /// per-pixel σz only. The VO's covariance carries its effect on the pose (frontend/depth_field.h).
  std::array<double, 3> frame_disparity_sigma{0, 0, 0};

  bool has_distortion() const;
  /// Pinhole projection of a point in the camera frame (no distortion).
  Eigen::Vector2d project(const Eigen::Vector3d& x_c) const { return {fx * x_c.x() / x_c.z() + cx, fy * x_c.y() / x_c.z() + cy}; }
  /// Back-projection of an undistorted pixel at depth z (paper eq. 1).
  Eigen::Vector3d backproject(const Eigen::Vector2d& uv, double z) const {
    return {(uv.x() - cx) / fx * z, (uv.y() - cy) / fy * z, z};
  }
  /// Applies the distortion model to an ideal (undistorted) pixel.
  Eigen::Vector2d distort(const Eigen::Vector2d& uv) const;
  /// Inverse of distort() by fixed-point iteration (converges for TUM/Kinect-size distortion).
  Eigen::Vector2d undistort(const Eigen::Vector2d& uv) const;
  double depth_sigma(double z) const { return depth_sigma_coeff * z * z; }
  /// Checks ranges; false with a reason in *error.
  bool IsValid(std::string* error) const;
};

/// The TUM RGB-D Freiburg 1 colour camera (Kinect v1; the figures of config/cameras/tum_fr1.yaml) under the given
/// name; the members the TUM page does not give keep CameraModel's defaults.
CameraModel tum_fr1_camera(const std::string& name);

}  // namespace vinav

// Keypoint undistortion and depth back-projection for registered RGB-D frames (paper eq. 1), with Kinect depth noise.
//
// Registered TUM/Kinect depth is aligned with the *raw* (distorted) colour image, so depth is sampled at the
// keypoint's raw pixel, while the 3-D point is built from the undistorted pixel by the pinhole model:
//   X = ((u - cx) / fx · z, (v - cy) / fy · z, z).
// When the depth image was taken at another instant than the colour image (TUM fr1: on average 10 ms earlier), the
// keypoint's point is read where it was in the depth image and moved to the colour instant (T_rgb_depth).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/geometry.h"

namespace vinav {

/// How a depth value is read at a sub-pixel keypoint location.
struct DepthSamplingOptions {
  /// true: bilinear interpolation of the four neighbours, accepted only when all four are valid and agree to
  /// within max_relative_jump (no interpolation across a depth edge); false: nearest pixel.
  bool bilinear = false;
  double max_relative_jump = 0.05;  ///< |z_i - z_j| / z allowed among the bilinear neighbours
  bool IsValid(std::string* error) const;
};

/// Depth (metres) at raw pixel (u, v) of a CV_32F depth image; nullopt when outside the image, invalid (0, NaN)
/// or outside [camera.depth_min, camera.depth_max].
std::optional<double> sample_depth(const cv::Mat& depth_m, const Eigen::Vector2d& uv_raw, const CameraModel& camera,
                                   const DepthSamplingOptions& options = {});

/// One keypoint in camera geometry: raw and undistorted pixel, and its 3-D point when depth is valid.
struct KeypointGeometry {
  Eigen::Vector2d uv_raw = Eigen::Vector2d::Zero();
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  ///< undistorted pixel (ideal pinhole)
  bool has_depth = false;
  Eigen::Vector3d x_c = Eigen::Vector3d::Zero();  ///< point in the camera frame (valid when has_depth)
  double sigma_z = 0.0;                            ///< Kinect depth σz = coeff·z² (m), when has_depth
};

/// Undistorts every keypoint and back-projects it with depth (depth may be empty: then no point has depth).
/// T_rgb_depth: the colour camera at the depth image's instant, in the colour camera at the colour instant (the
/// camera's motion over t_depth − t_rgb). When given, each keypoint's depth is sampled at the pixel its point had at
/// the depth instant (found from the depth at the keypoint's own pixel, refined once) and x_c is the point on the
/// keypoint's ray whose depth at the depth instant is the depth read there: the point at the colour instant. A
/// keypoint whose moved pixel has no valid depth gets none. Without it (simultaneous images) nothing moves.
std::vector<KeypointGeometry> compute_keypoint_geometry(const std::vector<cv::KeyPoint>& keypoints,
                                                        const cv::Mat& depth_m, const CameraModel& camera,
                                                        const DepthSamplingOptions& options = {},
                                                        const std::optional<Pose>& T_rgb_depth = std::nullopt);

/// Number of entries with has_depth.
int count_with_depth(const std::vector<KeypointGeometry>& geometry);

}  // namespace vinav

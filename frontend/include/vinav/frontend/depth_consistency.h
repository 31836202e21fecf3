// Do two registered depth images of the same surfaces agree under a relative pose? A sensor characterisation without
// ground truth (README "What the VO's covariance misses"): image a's points, moved into image b, against b's measured
// surface, as depth residuals along b's rays; their size against the Kinect depth model's σ, and how much of them a
// shared offset, a rigid pose correction and a smooth field over the image explain. Independent per-pixel noise (what
// the simulator renders by default and what the VO's covariance assumes) leaves residuals of the model's size that
// none of these explain (each fit takes about its number of parameters / samples of the sum of squares).
//
// Per sampled pixel of a (a grid): x_a = back-projection of its undistorted pixel at a's depth; x_b = T_b_a · x_a;
// b's surface there = the plane through b's measured point at the nearest pixel, its normal fitted to a window around
// it (depth edges, grazing surfaces and occlusions are skipped); residual r = (depth along x_b's ray where it meets
// that plane) − z(x_b), positive when a's point lies in front of b's surface. One pixel's noise from each image.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/geometry.h"

namespace vinav {

struct DepthPairOptions {
  int grid_step_px = 8;             ///< a's pixels sampled every this many pixels in u and v
  int plane_half_window = 6;        ///< b's surface normal: plane through (2h+1)² pixels around the projection ...
  int plane_stride_px = 2;          ///< ... this many pixels apart (13 x 13 px: a normal that noise does not tilt)
  int min_plane_points = 30;        ///< fewer valid pixels in the window: skipped
  double max_relative_jump = 0.03;  ///< a neighbour of b's pixel farther off than this · z: a depth edge, skipped
  double min_cos_incidence = 0.5;   ///< |cos| between b's ray and the plane's normal below this: grazing, skipped
  double max_residual_m = 0.05;     ///< larger residuals are occlusions or moved objects: skipped
  double disparity_step = 2.85e-3;  ///< quantisation of 1/z (1/m) in the σ model (DESIGN.md "Kinect depth")
  bool IsValid(std::string* error) const;
};

/// One residual sample.
struct DepthResidual {
  int grid_u = 0, grid_v = 0;                      ///< a's grid cell (pixel / grid_step_px)
  Eigen::Vector2d xy_b = Eigen::Vector2d::Zero();  ///< x_b's normalised image coordinates (x/z, y/z)
  double z_b = 0.0;                                ///< depth of x_b in b (m)
  double residual_m = 0.0;                         ///< r (m)
  double sigma_m = 0.0;                            ///< model σ of r: each image's pixel noise and quantisation
  Eigen::Matrix<double, 1, 6> J = Eigen::Matrix<double, 1, 6>::Zero();  ///< ∂r/∂[δp; δθ], x_b → x_b + δp + δθ × x_b
};

/// Residuals of a's grid points against b's surface, for one camera (its undistorted rays are computed once).
class DepthPairResiduals {
 public:
  /// Throws std::invalid_argument for an invalid camera or options.
  DepthPairResiduals(const CameraModel& camera, const DepthPairOptions& options = {});
  /// depth_a, depth_b: CV_32F metres (0 = invalid), registered to the raw colour image of the camera (as TUM and the
  /// simulator write them). Throws std::invalid_argument for images of another size or type.
  std::vector<DepthResidual> operator()(const cv::Mat& depth_a, const cv::Mat& depth_b, const Pose& T_b_a) const;

 private:
  /// Normalised ray (x/z, y/z) of raw pixel (u, v).
  const Eigen::Vector2d& ray(int u, int v) const { return rays_[static_cast<size_t>(v) * camera_.width + u]; }
  CameraModel camera_;
  DepthPairOptions options_;
  std::vector<Eigen::Vector2d> rays_;
};

/// What explains the residuals of one pair. Fits are weighted least squares on r/σ, nested: a shared offset; a
/// 6-DoF pose correction (which contains most of an offset); the pose correction plus a quadratic in b's image
/// coordinates of the disparity-like r/σ (σ ∝ z², so r/σ is a disparity error in units of the model's σ at 1 m).
struct DepthPairStructure {
  int samples = 0;
  double rms_normalised = 0.0;           ///< RMS of r/σ (1 = the model's noise)
  double robust_sigma_normalised = 0.0;  ///< 1.4826 · median |r/σ − median|
  double mean_normalised = 0.0;          ///< mean of r/σ
  double mean_mm = 0.0;                  ///< mean of r (mm)
  double explained_offset = 0.0;         ///< fraction of Σ(r/σ)² explained by the offset
  double explained_rigid = 0.0;          ///< ... by the pose correction
  double explained_smooth = 0.0;         ///< ... by the pose correction and the quadratic field together
  double null_offset = 0.0, null_rigid = 0.0,
         null_smooth = 0.0;  ///< what independent noise gives: parameters / samples
  /// A disparity offset and tilt over the image alone (no pose correction): r/σ = c0 + c1 x + c2 y in b's normalised
  /// image coordinates, and the fraction it explains (null: 3 / samples).
  Eigen::Vector3d plane_field = Eigen::Vector3d::Zero();
  double explained_plane = 0.0;
  Vec6 pose_correction = Vec6::Zero();  ///< [δp (m); δθ (rad)] of the rigid fit
  double neighbour_correlation = 0.0;   ///< correlation of r/σ after the smooth fit between grid neighbours (u+1)
};

DepthPairStructure analyse_depth_residuals(const std::vector<DepthResidual>& residuals);

}  // namespace vinav

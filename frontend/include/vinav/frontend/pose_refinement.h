// Motion-only refinement: the camera pose T_w_c that minimises a Huber-weighted reprojection error of known
// 3-D world points (the keyframes' points) in the current image. The current frame's depth is not used.
//
// Residual of observation i:  r_i = uv_i − π(T_w_c⁻¹ · X_i)  (undistorted pixels, pinhole π), minimised by
// Gauss-Newton with Levenberg damping over the perturbation [dp; dθ] of T_w_c (R = R̂·Exp(dθ), p = p̂ + dp),
// iteratively reweighted with Huber weights w = min(1, δ / |r_i|). After each round, observations with
// |r_i| > outlier_px are dropped and the pose is re-solved. The covariance is σ̂²·(JᵀWJ)⁻¹ with σ̂² the
// a-posteriori variance of unit weight.
#pragma once

#include <string>
#include <vector>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/geometry.h"

namespace vinav {

struct PoseRefinementOptions {
  int max_iterations = 8;       ///< Gauss-Newton iterations per round
  int rounds = 3;               ///< solve, drop outliers, solve again ...
  double huber_px = 1.5;        ///< Huber threshold δ (px)
  double outlier_px = 4.0;      ///< observations beyond this after a round are dropped (px)
  double min_depth_m = 0.1;     ///< points closer than this in front of the camera are skipped
  int min_observations = 15;    ///< fewer inliers: refinement fails (the caller keeps its initial pose)
  double max_correction_m = 0.10;    ///< a refined pose farther than this from the initial one is refused
  double max_correction_rad = 0.15;  ///< ... or rotated more than this
  bool IsValid(std::string* error) const;
};

struct PoseRefinementResult {
  bool ok = false;
  std::string reason;            ///< why not ok
  Pose T_w_c;                    ///< refined pose (the initial one when !ok)
  Mat6 cov = Mat6::Identity();   ///< of [dp; dθ] of T_w_c
  int observations = 0, inliers = 0, iterations = 0;
  double rmse_px = 0.0;          ///< over the inliers
  std::vector<char> inlier;      ///< per observation
};

/// One observation's residual r = uv − π(T_w_c⁻¹ · X) and its Jacobians on [dp; dθ] of T_w_c and on X.
struct ReprojectionTerm {
  Eigen::Vector2d r;
  Eigen::Matrix<double, 2, 6> J_pose;
  Eigen::Matrix<double, 2, 3> J_point;
};
/// R_c_w = T_w_c's rotation transposed (passed in so a loop computes it once); false (term unset) when X is closer
/// than min_depth_m in front of the camera.
bool reprojection_term(const Pose& T_w_c, const Mat3& R_c_w, const Vec3& X, const Eigen::Vector2d& uv,
                       const CameraModel& camera, double min_depth_m, ReprojectionTerm* term);
/// The Huber weight min(1, δ / e) of a residual of norm e.
inline double huber_weight(double e, double delta) { return e <= delta ? 1.0 : delta / e; }

/// x_w[i] is observed at the undistorted pixel uv[i]; weight[i] (optional, default 1) scales its information.
PoseRefinementResult refine_pose_reprojection(const Pose& T_w_c_initial, const std::vector<Vec3>& x_w,
                                              const std::vector<Eigen::Vector2d>& uv, const CameraModel& camera,
                                              const PoseRefinementOptions& options = {},
                                              const std::vector<double>& weight = {});

}  // namespace vinav

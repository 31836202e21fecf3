// Covariance of an estimated camera motion in vinav's convention: of [dp; dθ], with R = R̂·Exp(dθ), p = p̂ + dp.
#pragma once

#include <optional>
#include <vector>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/geometry.h"

namespace vinav {

/// Isotropic 1-σ (m) of a back-projected Kinect point: depth noise σz = coeff·z² and a lateral term from
/// pixel_sigma px of keypoint noise at that depth, combined as sqrt(σz² + 2·(z·pixel_sigma/f)²).
double point_sigma(const Eigen::Vector3d& x_c, const CameraModel& camera, double pixel_sigma = 1.0);

/// Covariance of [dp; dθ] of T_ref_cur fitted to x_ref ≈ T_ref_cur · x_cur, where pair i has isotropic residual
/// σ_i (sigma). With scale_by_residuals the result is multiplied by the a-posteriori variance factor
/// χ² / (3n − 6) (floored at 0.1), so it reflects the residuals actually seen. nullopt when the information matrix is singular or
/// not finite (fewer than 3 pairs, collinear points).
std::optional<Mat6> rigid_fit_covariance(const Pose& T_ref_cur, const std::vector<Vec3>& x_ref,
                                         const std::vector<Vec3>& x_cur, const std::vector<double>& sigma,
                                         bool scale_by_residuals = true);

/// Inverse of a 6x6 information matrix, checked: nullopt when it is not symmetric positive definite or the
/// result is not finite.
std::optional<Mat6> invert_information(const Mat6& information);

/// Maps the covariance of [dp; dθ] of T_w_c to that of T_a_c = T_w_a⁻¹ · T_w_c for a fixed (error-free) T_w_a:
/// dp_a = R_w_a^T dp, dθ unchanged.
Mat6 covariance_in_frame(const Mat6& cov_T_w_c, const Pose& T_w_a);

}  // namespace vinav

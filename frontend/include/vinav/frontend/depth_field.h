// How a keyframe's per-frame depth error moves the poses refined against its points (CameraModel::
// frame_disparity_sigma). Unlike the per-pixel noise, a disparity error the whole frame shares does not average out
// over its keypoints: every pose refined against that keyframe's points shifts by the same linear function of it, so
// the keyframe chain carries it as one error per keyframe, correlated across all its edges (pose_chain.h).
#pragma once

#include <array>
#include <vector>

#include "vinav/frontend/pose_chain.h"
#include "vinav/frontend/pose_refinement.h"
#include "vinav/sensors/camera.h"
#include "vinav/sensors/geometry.h"

namespace vinav {

/// The shift of a keyframe point's world position T_w_k·x_k per unit-σ disparity error of the keyframe's depth:
/// δ(1/z) = σ₀n₀ + σ₁n₁x + σ₂n₂y moves x_k along its ray by δz = −z²·δ(1/z), so column j is −z·(R_w_k·x_k)·σⱼbⱼ with
/// b = [1, x/z, y/z].
Eigen::Matrix3d point_shift_per_disparity_sigma(const Pose& T_w_k, const Vec3& x_k, const std::array<double, 3>& sigma);

/// For a pose refined by refine_pose_reprojection (`refined`: its pose and inlier flags, on the same observations
/// x_w, uv), the shift of [dp; dθ] of T_w_c per unit-σ disparity error of each group of observations (group[i] in
/// [0, groups): the keyframe observation i's point came from; dx_dn[i] its point_shift_per_disparity_sigma). At the
/// optimum the Gauss-Newton step absorbs a point shift: δξ = −H⁻¹ Σᵢ wᵢ J_poseᵢᵀ J_pointᵢ dx_dnᵢ (the refinement's
/// final Huber weights and H). Empty when the refinement did not succeed.
std::vector<Mat63> refined_pose_depth_field_sensitivity(const PoseRefinementResult& refined,
                                                        const std::vector<Vec3>& x_w,
                                                        const std::vector<Eigen::Vector2d>& uv,
                                                        const std::vector<Eigen::Matrix3d>& dx_dn,
                                                        const std::vector<int>& group, int groups,
                                                        const CameraModel& camera, const PoseRefinementOptions& options);

}  // namespace vinav

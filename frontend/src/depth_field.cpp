// Sensitivity of a refined pose to its keyframes' per-frame disparity errors.
#include "vinav/frontend/depth_field.h"

#include "vinav/frontend/pose_covariance.h"

namespace vinav {

Eigen::Matrix3d point_shift_per_disparity_sigma(const Pose& T_w_k, const Vec3& x_k, const std::array<double, 3>& sigma) {
  const double z = x_k.z();
  const Vec3 along = -z * (T_w_k.q * x_k);
  Eigen::Matrix3d d;
  d.col(0) = along * sigma[0];
  d.col(1) = along * (sigma[1] * x_k.x() / z);
  d.col(2) = along * (sigma[2] * x_k.y() / z);
  return d;
}

std::vector<Mat63> refined_pose_depth_field_sensitivity(const PoseRefinementResult& refined,
                                                        const std::vector<Vec3>& x_w,
                                                        const std::vector<Eigen::Vector2d>& uv,
                                                        const std::vector<Eigen::Matrix3d>& dx_dn,
                                                        const std::vector<int>& group, int groups,
                                                        const CameraModel& camera, const PoseRefinementOptions& o) {
  if (!refined.ok || groups <= 0 || x_w.size() != uv.size() || dx_dn.size() != x_w.size() ||
      group.size() != x_w.size() || refined.inlier.size() != x_w.size())
    return {};
  const Pose& T = refined.T_w_c;
  const Mat3 Rt = T.q.toRotationMatrix().transpose();
  Mat6 H = Mat6::Zero();
  std::vector<Mat63> rhs(static_cast<size_t>(groups), Mat63::Zero());
  ReprojectionTerm term;
  for (size_t i = 0; i < x_w.size(); ++i) {
    if (!refined.inlier[i] || group[i] < 0 || group[i] >= groups) continue;
    if (!reprojection_term(T, Rt, x_w[i], uv[i], camera, o.min_depth_m, &term)) continue;
    const double w = huber_weight(term.r.norm(), o.huber_px);
    H.noalias() += w * term.J_pose.transpose() * term.J_pose;
    rhs[static_cast<size_t>(group[i])].noalias() += w * term.J_pose.transpose() * (term.J_point * dx_dn[i]);
  }
  const std::optional<Mat6> H_inv = invert_information(H);
  if (!H_inv) return {};
  for (Mat63& s : rhs) s = -(*H_inv) * s;
  return rhs;
}

}  // namespace vinav

// Tests of the refined pose's sensitivity to its keyframes' per-frame disparity errors: the linear prediction against
// re-refining on points actually moved by such an error, on a synthetic scene with two keyframes.
#include "vinav/frontend/depth_field.h"

#include <gtest/gtest.h>

#include <random>

namespace vinav {
namespace {

struct TwoKeyframeScene {
  CameraModel cam;
  Pose T_w_c{so3_exp(Vec3(0.02, -0.05, 0.01)), Vec3(0.1, -0.05, 0.02)};
  Pose T_w_k[2] = {Pose(), Pose(so3_exp(Vec3(0.0, 0.08, 0.0)), Vec3(-0.15, 0.0, 0.05))};
  std::vector<Vec3> x_k;            // in its keyframe's frame
  std::vector<int> group;
  std::vector<Eigen::Vector2d> uv;  // exact projections into the current camera
  std::array<double, 3> sigma{7.6e-3, 6.5e-3, 14.9e-3};

  TwoKeyframeScene() {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.45, 0.45), z(0.8, 3.0);
    for (int i = 0; i < 400; ++i) {
      const int g = i % 2;
      const double zi = z(rng);
      const Vec3 x(u(rng) * zi, u(rng) * zi * 0.75, zi);
      const Vec3 xc = T_w_c.inverse() * (T_w_k[g] * x);
      if (xc.z() < 0.5) continue;
      x_k.push_back(x);
      group.push_back(g);
      uv.push_back(cam.project(xc));
    }
  }
  /// World points with keyframe g's disparity error n[g] (units of σ) applied exactly: 1/z + Σ σⱼ nⱼ bⱼ.
  std::vector<Vec3> world_points(const Eigen::Vector3d n[2]) const {
    std::vector<Vec3> x_w;
    for (size_t i = 0; i < x_k.size(); ++i) {
      const Vec3& x = x_k[i];
      const Eigen::Vector3d& e = n[group[i]];
      const double inv_z = 1.0 / x.z() + sigma[0] * e[0] + sigma[1] * e[1] * x.x() / x.z() + sigma[2] * e[2] * x.y() / x.z();
      x_w.push_back(T_w_k[group[i]] * (x / x.z() / inv_z));
    }
    return x_w;
  }
};

TEST(DepthField, PointShiftIsTheDisparityErrorAlongTheRay) {
  const TwoKeyframeScene s;
  const Vec3 x(0.4, -0.3, 1.5);
  const Eigen::Matrix3d d = point_shift_per_disparity_sigma(s.T_w_k[1], x, s.sigma);
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d n[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    n[1][j] = 1e-3;
    TwoKeyframeScene one = s;
    one.x_k = {x};
    one.group = {1};
    const Vec3 moved = one.world_points(n)[0];
    EXPECT_LT((moved - s.T_w_k[1] * x - 1e-3 * d.col(j)).norm(), 1e-3 * d.col(j).norm() * 1e-2) << j;
  }
}

TEST(DepthField, RefinedPoseShiftMatchesTheLinearPrediction) {
  const TwoKeyframeScene s;
  const Eigen::Vector3d zero[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const std::vector<Vec3> x_true = s.world_points(zero);
  PoseRefinementOptions o;
  const PoseRefinementResult at_truth = refine_pose_reprojection(s.T_w_c, x_true, s.uv, s.cam, o);
  ASSERT_TRUE(at_truth.ok) << at_truth.reason;
  std::vector<Eigen::Matrix3d> dx_dn;
  for (size_t i = 0; i < s.x_k.size(); ++i)
    dx_dn.push_back(point_shift_per_disparity_sigma(s.T_w_k[s.group[i]], s.x_k[i], s.sigma));
  const std::vector<Mat63> S =
      refined_pose_depth_field_sensitivity(at_truth, x_true, s.uv, dx_dn, s.group, 2, s.cam, o);
  ASSERT_EQ(S.size(), 2u);
  // An error of keyframe 0 and a different one of keyframe 1 at once, a quarter σ (first order: at one σ the far
  // points' 1/z moves by a few per cent and the prediction is 12 % off).
  const Eigen::Vector3d n[2] = {0.25 * Eigen::Vector3d(1.0, -0.5, 0.8), 0.25 * Eigen::Vector3d(-0.7, 1.2, 0.4)};
  const PoseRefinementResult moved = refine_pose_reprojection(s.T_w_c, s.world_points(n), s.uv, s.cam, o);
  ASSERT_TRUE(moved.ok) << moved.reason;
  const Vec6 actual = s.T_w_c.boxminus(moved.T_w_c);
  const Vec6 predicted = S[0] * n[0] + S[1] * n[1];
  EXPECT_GT(actual.head<3>().norm(), 2e-4);  // the error does move the pose (a fraction of a millimetre)
  EXPECT_LT((actual - predicted).norm(), 0.05 * actual.norm()) << actual.transpose() << "\n" << predicted.transpose();
  // Each keyframe's own error alone moves it by its own sensitivity.
  const Eigen::Vector3d only0[2] = {n[0], Eigen::Vector3d::Zero()};
  const Vec6 a0 = s.T_w_c.boxminus(refine_pose_reprojection(s.T_w_c, s.world_points(only0), s.uv, s.cam, o).T_w_c);
  EXPECT_LT((a0 - S[0] * n[0]).norm(), 0.05 * a0.norm());
}

TEST(DepthField, NoSensitivityWithoutASuccessfulRefinementOrMatchingSizes) {
  const TwoKeyframeScene s;
  PoseRefinementResult failed;
  EXPECT_TRUE(refined_pose_depth_field_sensitivity(failed, {}, {}, {}, {}, 1, s.cam, {}).empty());
  PoseRefinementResult ok;
  ok.ok = true;
  ok.inlier = {1};
  EXPECT_TRUE(
      refined_pose_depth_field_sensitivity(ok, {Vec3(0, 0, 1)}, {}, {Eigen::Matrix3d::Zero()}, {0}, 1, s.cam, {}).empty());
}

}  // namespace
}  // namespace vinav

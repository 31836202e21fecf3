// Alignment (SE(3), Sim(3), position + yaw, none) recovers random transforms to 1e-9; statistics as numpy.
#include <gtest/gtest.h>

#include <random>

#include "vinav/eval/metrics/metrics.h"
#include "vinav/sensors/geometry.h"

namespace vinav {
namespace {

Eigen::Matrix3Xd random_points(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Eigen::Matrix3Xd p(3, n);
  for (int k = 0; k < n; ++k) p.col(k) = Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng));
  return p;
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.5);
  return so3_exp_matrix(Eigen::Vector3d(g(rng), g(rng), g(rng)));
}

TEST(Alignment, RecoversRandomSE3) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix3Xd est = random_points(rng, 3 + trial % 40);
    const Eigen::Matrix3d R = random_rotation(rng);
    const Eigen::Vector3d t = Eigen::Vector3d(rng() % 100, rng() % 100, rng() % 100) * 0.1 - Eigen::Vector3d::Constant(5);
    const Eigen::Matrix3Xd gt = (R * est).colwise() + t;
    const Alignment a = align_points(est, gt, AlignMode::SE3);
    EXPECT_LT((a.R - R).cwiseAbs().maxCoeff(), 1e-9) << trial;
    EXPECT_LT((a.t - t).cwiseAbs().maxCoeff(), 1e-9) << trial;
    EXPECT_EQ(a.scale, 1.0);
  }
}

TEST(Alignment, RecoversRandomSim3) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> log_s(std::log(0.1), std::log(10.0));
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix3Xd est = random_points(rng, 3 + trial % 40);
    const Eigen::Matrix3d R = random_rotation(rng);
    const double s = std::exp(log_s(rng));
    const Eigen::Vector3d t(1.5, -2.0, 0.25 * trial);
    const Eigen::Matrix3Xd gt = ((s * R) * est).colwise() + t;
    const Alignment a = align_points(est, gt, AlignMode::Sim3);
    EXPECT_LT((a.R - R).cwiseAbs().maxCoeff(), 1e-9) << trial;
    EXPECT_LT((a.t - t).cwiseAbs().maxCoeff(), 1e-9) << trial;
    EXPECT_NEAR(a.scale, s, 1e-9 * s) << trial;
    // SE3 cannot explain a scale: its residual is not zero.
    if (std::abs(s - 1.0) > 0.05) {
      const Alignment b = align_points(est, gt, AlignMode::SE3);
      EXPECT_GT(((b.R * est).colwise() + b.t - gt).norm(), 1e-3);
    }
  }
}

TEST(Alignment, PosYawRecoversYawAndTranslationOnly) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3Xd est = random_points(rng, 2 + trial % 30);
    const double yaw = -3.0 + 0.12 * trial;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d t(0.3, 2.0, -1.0);
    const Alignment a = align_points(est, (R * est).colwise() + t, AlignMode::PosYaw);
    EXPECT_LT((a.R - R).cwiseAbs().maxCoeff(), 1e-9) << trial;
    EXPECT_LT((a.t - t).cwiseAbs().maxCoeff(), 1e-9) << trial;
  }
  // With a roll in the true transform, position+yaw keeps z as z: R stays a rotation about z.
  const Eigen::Matrix3Xd est = random_points(rng, 30);
  const Eigen::Matrix3d R = so3_exp_matrix(Eigen::Vector3d(0.2, 0, 0.7));
  const Alignment a = align_points(est, R * est, AlignMode::PosYaw);
  EXPECT_NEAR(a.R(2, 2), 1.0, 1e-15);
  EXPECT_NEAR(a.R(0, 2), 0.0, 1e-15);
}

TEST(Alignment, NeverAReflection) {
  std::mt19937 rng(4);
  const Eigen::Matrix3Xd est = random_points(rng, 20);
  Eigen::Matrix3Xd mirrored = est;
  mirrored.row(2) *= -1.0;
  const Alignment a = align_points(est, mirrored, AlignMode::SE3);
  EXPECT_NEAR(a.R.determinant(), 1.0, 1e-12);
}

TEST(Alignment, NoneIsIdentityAndBadInputThrows) {
  std::mt19937 rng(5);
  const Eigen::Matrix3Xd p = random_points(rng, 5);
  const Alignment a = align_points(p, p * 2.0, AlignMode::None);
  EXPECT_EQ(a.R, Eigen::Matrix3d::Identity());
  EXPECT_EQ(a.t, Eigen::Vector3d::Zero());
  EXPECT_THROW(align_points(p.leftCols(2), p.leftCols(2), AlignMode::SE3), std::invalid_argument);
  EXPECT_THROW(align_points(p.leftCols(1), p.leftCols(1), AlignMode::PosYaw), std::invalid_argument);
  EXPECT_THROW(align_points(p, p.leftCols(4), AlignMode::SE3), std::invalid_argument);
  Eigen::Matrix3Xd line(3, 10);
  for (int k = 0; k < 10; ++k) line.col(k) = Eigen::Vector3d(1, 2, 3) * k;
  EXPECT_THROW(align_points(line, line, AlignMode::SE3), std::invalid_argument);
  Eigen::Matrix3Xd bad = p;
  bad(1, 2) = std::nan("");
  EXPECT_THROW(align_points(bad, p, AlignMode::SE3), std::invalid_argument);
}

TEST(Alignment, ApplyAlignmentMovesWholePoses) {
  Alignment a;
  a.R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  a.t = Eigen::Vector3d(1, 0, 0);
  a.scale = 2.0;
  const std::vector<StampedPose> in = {StampedPose{7, Quat::Identity(), Vec3(1, 0, 0)}};
  const auto out = apply_alignment(a, in);
  EXPECT_EQ(out[0].t, 7);
  EXPECT_LT((out[0].p - Vec3(1, 2, 0)).norm(), 1e-15);
  EXPECT_LT(out[0].q.angularDistance(Quat(a.R)), 1e-15);
}

TEST(Stats, AsNumpy) {
  const ErrorStats s = compute_stats({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);  // even count: mean of the middle two
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // ddof = 0
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(compute_stats({5.0, 1.0, 3.0}).median, 3.0);
  EXPECT_THROW(compute_stats({}), std::invalid_argument);
  EXPECT_THROW(compute_stats({1.0, INFINITY}), std::invalid_argument);
}

TEST(AlignMode, Names) {
  for (AlignMode m : {AlignMode::SE3, AlignMode::Sim3, AlignMode::PosYaw, AlignMode::None})
    EXPECT_EQ(parse_align_mode(to_string(m)), m);
  EXPECT_FALSE(parse_align_mode("SE3x").has_value());
  EXPECT_EQ(parse_delta_unit("s"), DeltaUnit::Seconds);
  EXPECT_EQ(parse_delta_unit("frames"), DeltaUnit::Frames);
  EXPECT_FALSE(parse_delta_unit("m").has_value());
}

}  // namespace
}  // namespace vinav

// Tests of IMU (linear) and pose (slerp) interpolation at arbitrary stamps.
#include "vinav/sensors/interpolation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vinav {
namespace {

TEST(Interpolation, ImuLinearBetweenTwoSamples) {
  ImuSample a, b;
  a.t = 1403715273262142976LL;  // large stamps: s must be computed from int64 differences
  b.t = a.t + 5000000;
  a.gyro = Vec3(1, 2, 3);
  b.gyro = Vec3(3, 2, 1);
  a.accel = Vec3(0, 0, 9);
  b.accel = Vec3(0, 0, 10);
  const ImuSample m = interpolate_imu(a, b, a.t + 1250000);
  EXPECT_EQ(m.t, a.t + 1250000);
  EXPECT_NEAR((m.gyro - Vec3(1.5, 2, 2.5)).norm(), 0, 1e-15);
  EXPECT_NEAR(m.accel.z(), 9.25, 1e-15);
  EXPECT_EQ(interpolate_imu(a, b, a.t).gyro, a.gyro);
  EXPECT_EQ(interpolate_imu(a, b, b.t).gyro, b.gyro);
  EXPECT_THROW(interpolate_imu(a, b, b.t + 1), std::invalid_argument);
  EXPECT_THROW(interpolate_imu(b, a, b.t), std::invalid_argument);
}

TEST(Interpolation, ImuFromLog) {
  std::vector<ImuSample> log(5);
  for (int i = 0; i < 5; ++i) {
    log[i].t = 1000 + 10 * i;
    log[i].gyro = Vec3::Constant(i);
  }
  EXPECT_FALSE(interpolate_imu(log, 999).has_value());
  EXPECT_FALSE(interpolate_imu(log, 1041).has_value());
  EXPECT_FALSE(interpolate_imu(std::vector<ImuSample>{}, 5).has_value());
  EXPECT_EQ(interpolate_imu(log, 1020)->gyro.x(), 2.0);
  EXPECT_NEAR(interpolate_imu(log, 1037)->gyro.x(), 3.7, 1e-14);
  EXPECT_EQ(interpolate_imu(log, 1040)->gyro.x(), 4.0);
}

TEST(Interpolation, PoseSlerpAndLinear) {
  const Vec3 axis = Vec3(1, 2, -0.5).normalized();
  std::vector<StampedPose> traj;
  for (int i = 0; i < 4; ++i)
    traj.push_back(StampedPose{i * 100, Quat(Eigen::AngleAxisd(0.4 * i, axis)), Vec3(i, -2.0 * i, 0.5)});
  const auto mid = interpolate_pose(traj, 130);
  ASSERT_TRUE(mid.has_value());
  EXPECT_EQ(mid->t, 130);
  EXPECT_LT(mid->q.angularDistance(Quat(Eigen::AngleAxisd(0.52, axis))), 1e-12);
  EXPECT_LT((mid->p - Vec3(1.3, -2.6, 0.5)).norm(), 1e-12);
  EXPECT_FALSE(interpolate_pose(traj, -1).has_value());
  EXPECT_FALSE(interpolate_pose(traj, 301).has_value());
  EXPECT_LT(interpolate_pose(traj, 300)->q.angularDistance(traj[3].q), 1e-15);
  // A gap larger than max_gap_ns gives no pose.
  EXPECT_FALSE(interpolate_pose(traj, 150, 99).has_value());
  EXPECT_TRUE(interpolate_pose(traj, 150, 100).has_value());
}

TEST(Interpolation, SlerpTakesTheShortWayAcrossQuaternionSignFlip) {
  // q and -q are the same rotation; a TUM file may flip the sign between lines.
  const Quat a(Eigen::AngleAxisd(0.1, Vec3::UnitZ()));
  Quat b(Eigen::AngleAxisd(0.3, Vec3::UnitZ()));
  b.coeffs() = -b.coeffs();
  const std::vector<StampedPose> traj = {StampedPose{0, a, Vec3::Zero()}, StampedPose{10, b, Vec3::Zero()}};
  const auto m = interpolate_pose(traj, 5);
  EXPECT_NEAR(rotation_angle(m->q, Quat(Eigen::AngleAxisd(0.2, Vec3::UnitZ()))), 0.0, 1e-12);
}

}  // namespace
}  // namespace vinav

// Standstill detection, static coarse alignment and zero-velocity updates on synthetic IMU data.
#include "vinav/estimation/alignment.h"

#include <gtest/gtest.h>

#include <random>

#include "vinav/estimation/fusion.h"
#include "imu_test_constants.h"

namespace vinav {
namespace {

using test::kG;
using test::kStep;

// 2 s of shaking, then 5 s still with a tilt, gyro bias and white noise (EuRoC datasheet level).
std::vector<ImuSample> log_with_static_part(const Quat& q_w_b, const Vec3& bg, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  std::vector<ImuSample> out;
  const double sg = 1.7e-4 * std::sqrt(200.0), sa = 2e-3 * std::sqrt(200.0);
  for (int k = 0; k < 1400; ++k) {
    ImuSample s;
    s.t = k * kStep;
    const Vec3 f = q_w_b.conjugate() * Vec3(0, 0, kG);
    if (k < 400) {
      s.gyro = Vec3(0.5 * std::sin(0.05 * k), 0.3, -0.2);
      s.accel = f + Vec3(std::sin(0.1 * k), 0.5, 0);
    } else {
      s.gyro = bg + sg * Vec3(n(rng), n(rng), n(rng));
      s.accel = f + sa * Vec3(n(rng), n(rng), n(rng));
    }
    out.push_back(s);
  }
  return out;
}

TEST(Alignment, RecoversRollPitchAndGyroBiasFromTheStaticWindow) {
  const Quat q = so3_exp(Vec3(0.1, -0.2, 0.0));
  const Vec3 bg(0.002, -0.001, 0.003);
  const auto imu = log_with_static_part(q, bg, 1);
  AlignmentOptions o;
  const AlignmentResult r = static_coarse_alignment(imu, o, 200.0);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_GE(r.t_begin, 400 * kStep);  // the shaking is not part of the window
  EXPECT_LT((r.gyro_bias - bg).norm(), 5e-4);
  // Roll/pitch: the body's up axis in W agrees with the truth's to the accelerometer noise.
  const Vec3 up_est = r.q_w_b.conjugate() * Vec3::UnitZ(), up_true = q.conjugate() * Vec3::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, up_est.dot(up_true))), 1e-3);
  // A log that never stops has no static window, and says so.
  std::vector<ImuSample> moving(imu.begin(), imu.begin() + 400);
  const AlignmentResult none = static_coarse_alignment(moving, o, 200.0);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.reason.find("no static window"), std::string::npos);
}

TEST(Alignment, ZeroVelocityUpdatesHoldAStillFilter) {
  const auto imu = log_with_static_part(Quat::Identity(), Vec3::Zero(), 2);
  FusionOptions o;
  o.zupt = true;
  NavState x0;
  x0.t = imu[500].t;
  x0.v = Vec3(0.05, -0.05, 0.0);  // a wrong initial velocity: ZUPTs remove it
  const std::vector<ImuSample> still(imu.begin() + 500, imu.end());
  const FusionOutput out = run_loose_fusion(still, {}, o, x0, initial_covariance(0.01, 0.1, 0.01, o.filter.imu));
  EXPECT_GT(out.counts.zupts, 30);
  EXPECT_EQ(out.counts.epochs, 0);
  // Without ZUPTs the position drifts by the initial velocity (4.5 s × 7 cm/s).
  FusionOptions off = o;
  off.zupt = false;
  const FusionOutput drift = run_loose_fusion(still, {}, off, x0, initial_covariance(0.01, 0.1, 0.01, off.filter.imu));
  EXPECT_GT((drift.body.back().p - x0.p).norm(), 0.2);
  EXPECT_LT((out.body.back().p - x0.p).norm(), 0.05);
}

}  // namespace
}  // namespace vinav

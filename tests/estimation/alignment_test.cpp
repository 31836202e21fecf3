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

TEST(Alignment, TheStartFromTheImuIsTheStaticWindowsEndOrLevelJustBeforeTheFirstMeasurement) {
  const Quat q = so3_exp(Vec3(0.1, -0.2, 0.0));
  const Vec3 bg(0.002, -0.001, 0.003);
  const auto imu = log_with_static_part(q, bg, 2);
  AlignmentOptions o;
  const AlignmentResult still = static_coarse_alignment(imu, o, 200.0);
  ASSERT_TRUE(still.ok) << still.reason;
  const ImuStart s = start_from_imu(imu, still, Timestamp{450 * kStep});  // the measurement does not move it
  EXPECT_EQ(s.kind, "static");
  EXPECT_EQ(s.x0.t, std::min(still.t_end, imu.back().t - 1));  // this window runs to the log's last sample
  EXPECT_TRUE(s.x0.q.isApprox(still.q_w_b));
  EXPECT_TRUE(s.x0.bg.isApprox(still.gyro_bias));
  EXPECT_DOUBLE_EQ(s.sigma_v, 0.01);  // at rest

  // Moving from the start: levelled from the first 0.5 s's mean force, 1 ns before the first measurement.
  std::vector<ImuSample> moving(imu.begin(), imu.begin() + 400);
  const AlignmentResult none = static_coarse_alignment(moving, o, 200.0);
  ASSERT_FALSE(none.ok);
  const ImuStart m = start_from_imu(moving, none, Timestamp{150 * kStep});
  EXPECT_EQ(m.kind, "level-from-mean-accel");
  EXPECT_EQ(m.x0.t, 150 * kStep - 1);
  Vec3 f = Vec3::Zero();
  for (int k = 0; k < 100; ++k) f += moving[k].accel;  // 0.5 s at 200 Hz
  EXPECT_LT((m.x0.q * f.normalized() - Vec3::UnitZ()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(m.sigma_att, 5.0 * M_PI / 180.0);
  EXPECT_DOUBLE_EQ(m.sigma_v, 0.3);
  // No measurement: the log's start; one before the log or after it: clamped inside it.
  EXPECT_EQ(start_from_imu(moving, none, std::nullopt).x0.t, moving.front().t);
  EXPECT_EQ(start_from_imu(moving, none, Timestamp{-5}).x0.t, moving.front().t);
  EXPECT_EQ(start_from_imu(moving, none, Timestamp{1'000 * kStep}).x0.t, moving.back().t - 1);
  EXPECT_THROW(start_from_imu({moving.front()}, none, std::nullopt), std::invalid_argument);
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

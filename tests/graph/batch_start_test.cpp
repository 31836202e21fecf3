// The batch start (batch_start.h): a moving start's velocity and tilt recovered from the first seconds of motions.
#include "vinav/estimation/graph/batch_start.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "graph_test_utils.h"
#include "vinav/sensors/geometry.h"

namespace vinav {
namespace {

// Camera frames every period_s along the world, the camera at T_b_c; the truth's motions between them, exact.
struct Frames {
  std::vector<PoseMeasurement> relative, absolute;
  std::vector<Timestamp> t;
};

Frames frames_of(const test::World& w, double period_s, const Pose& T_b_c) {
  Frames f;
  const size_t step = static_cast<size_t>(std::llround(period_s * 200));
  for (size_t k = 0; k < w.imu.size(); k += step) {
    const Pose T_w_c = w.truth[k].pose() * T_b_c;
    PoseMeasurement a;
    a.t_ref = a.t_cur = w.imu[k].t;
    a.q = T_w_c.q, a.p = T_w_c.p;
    a.cov = Mat6::Identity() * 1e-6;
    if (!f.t.empty()) {
      const Pose T_ref = w.at(f.t.back()).pose() * T_b_c;
      const Pose T_cc = T_ref.inverse() * T_w_c;
      PoseMeasurement r = a;
      r.t_ref = f.t.back();
      r.q = T_cc.q, r.p = T_cc.p;
      r.cov = Mat6::Identity() * 2e-6;  // the sum of the two absolute ones, as the differenced poses get
      f.relative.push_back(r);
    }
    f.absolute.push_back(a);
    f.t.push_back(w.imu[k].t);
  }
  return f;
}

FusionOptions options_for_test(const Pose& T_b_c) {
  FusionOptions o;
  o.filter.imu.rate_hz = 200;
  o.filter.imu.gyro_noise_density = 1e-4;
  o.filter.imu.accel_noise_density = 1e-3;
  o.filter.imu.gyro_random_walk = 1e-6;
  o.filter.imu.accel_random_walk = 1e-5;
  o.filter.robust.mode = RobustOptions::Mode::Off;
  o.coupling.mode = CouplingOptions::Mode::Relative;
  o.coupling.T_b_c = T_b_c;
  return o;
}

// A start as `vinav run` guesses it for a moving body: at rest (0.6 m/s off), tilted 3° off the truth.
NavState guessed_start(const NavState& truth) {
  NavState x = truth;
  x.v.setZero();
  x.q = (x.q * so3_exp(Vec3(3.0 * test::kDeg, -2.0 * test::kDeg, 0.0))).normalized();
  return x;
}

TEST(BatchStart, RecoversTheVelocityAndTiltOfAMovingStart) {
  const test::World w = test::moving_world(6.0);
  const Pose T_b_c(so3_exp(Vec3(-M_PI / 2, 0, -M_PI / 2)), Vec3(0.1, 0.0, 0.05));
  const Frames f = frames_of(w, 0.5, T_b_c);
  const FusionOptions o = options_for_test(T_b_c);
  const NavState x0 = guessed_start(w.truth.front());
  Mat15 P0 = initial_covariance(0.01, 0.3, 5.0 * test::kDeg, o.filter.imu);
  fix_start_gauge(x0.q, &P0);
  BatchStartOptions bo;
  bo.span_s = 2.0;
  const BatchStart b = batch_start(w.imu, f.relative, o, x0, P0, bo);
  ASSERT_TRUE(b.ok) << b.message;
  // Frames at 0, 0.5, ... 2.0 s: four motions; the filter starts at the 2.0 s frame, its motion the chain's start.
  EXPECT_EQ(b.motions, 4);
  EXPECT_EQ(b.first_measurement, 3u);
  EXPECT_EQ(b.x0.t, f.t[4]);
  EXPECT_EQ(b.keyframes.size(), 5u);
  const NavState& truth = w.at(b.x0.t);
  EXPECT_LT((b.x0.v - truth.v).norm(), 1e-3) << "guessed with an error of " << truth.v.norm() << " m/s";
  EXPECT_LT(rotation_angle(b.x0.q, truth.q), 1e-3) << "guessed 3.6 deg off";
  EXPECT_LT((b.x0.p - truth.p).norm(), 1e-3);
  // Its covariance: symmetric, positive definite, the velocity now known to well under the 0.3 m/s of the guess.
  EXPECT_LT((b.P0 - b.P0.transpose()).norm(), 1e-12);
  EXPECT_EQ(Eigen::LLT<Mat15>(b.P0).info(), Eigen::Success);
  EXPECT_LT(std::sqrt(b.P0.block<3, 3>(kDv, kDv).trace() / 3), 0.05);
  EXPECT_NE(b.message.find("4 motions"), std::string::npos) << b.message;
  // Its body trajectory ends at the filter's start.
  ASSERT_FALSE(b.body.empty());
  EXPECT_LE(b.body.back().t, b.x0.t);
}

TEST(BatchStart, AbsolutePosesGiveTheSameStartAsTheirMotions) {
  const test::World w = test::moving_world(4.0);
  const Pose T_b_c;
  const Frames f = frames_of(w, 0.5, T_b_c);
  FusionOptions o = options_for_test(T_b_c);
  const NavState x0 = guessed_start(w.truth.front());
  Mat15 P0 = initial_covariance(0.01, 0.3, 5.0 * test::kDeg, o.filter.imu);
  BatchStartOptions bo;
  bo.span_s = 2.0;
  const BatchStart from_motions = batch_start(w.imu, f.relative, o, x0, P0, bo);
  o.coupling.mode = CouplingOptions::Mode::Absolute;
  const BatchStart from_poses = batch_start(w.imu, f.absolute, o, x0, P0, bo);
  ASSERT_TRUE(from_motions.ok && from_poses.ok) << from_motions.message << " / " << from_poses.message;
  EXPECT_EQ(from_poses.x0.t, from_motions.x0.t);
  EXPECT_LT((from_poses.x0.v - from_motions.x0.v).norm(), 1e-6);
  EXPECT_LT((from_poses.P0 - from_motions.P0).norm(), 1e-9);
  // The poses start at frame 0: the filter's first measurement is the window's last pose (index 4 of 0..4).
  EXPECT_EQ(from_poses.first_measurement, 4u);
}

TEST(BatchStart, TooFewMotionsOrAFailedFrameAreSaidNotSolved) {
  const test::World w = test::moving_world(4.0);
  const Pose T_b_c;
  const Frames f = frames_of(w, 1.0, T_b_c);
  const FusionOptions o = options_for_test(T_b_c);
  const NavState x0 = guessed_start(w.truth.front());
  const Mat15 P0 = initial_covariance(0.01, 0.3, 5.0 * test::kDeg, o.filter.imu);
  BatchStartOptions bo;
  bo.span_s = 1.5;  // one motion inside
  const BatchStart b = batch_start(w.imu, f.relative, o, x0, P0, bo);
  EXPECT_FALSE(b.ok);
  EXPECT_EQ(b.message, "batch start: 1 motion(s) from the start within 1.50 s (needs 2)");
  // Failed frames carry no motion.
  std::vector<PoseMeasurement> failed = f.relative;
  failed[1].status = PoseMeasurement::Status::TooFewMatches;
  bo.span_s = 2.5;
  EXPECT_FALSE(batch_start(w.imu, failed, o, x0, P0, bo).ok);
  bo.span_s = 0;
  EXPECT_THROW(batch_start(w.imu, f.relative, o, x0, P0, bo), std::invalid_argument);
}

}  // namespace
}  // namespace vinav

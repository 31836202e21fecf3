// The camera-IMU time offset td as a graph variable: the time-offset factors' Jacobians against numeric ones, td
// recovered by the batch and the window from a wrong start on a synthetic problem whose fixes are stamped on a camera
// clock behind the IMU, and the trajectory as good as with the true td given.
#include <gtest/gtest.h>

#include "graph_test_utils.h"
#include "test_utils.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/sliding_window.h"

namespace vinav {
namespace {

constexpr double kTrueTd = 0.015;  // t_imu = t_cam + td
constexpr Timestamp kTrueTdNs = 15'000'000;

TEST(TimeOffsetFactors, JacobiansInTheErrorStateAndTdMatchNumericOnes) {
  const test::World w = test::make_world(1.0);
  std::vector<GraphKeyframe> kfs = {GraphKeyframe::from(w.truth[0]), GraphKeyframe::from(w.truth[100])};
  Eigen::VectorXd d0(30);
  for (int i = 0; i < 30; ++i) d0[i] = 0.01 * std::sin(2.0 + 1.9 * i);
  kfs = test::perturbed(kfs, d0);
  const double td = 0.012, td0 = 0.004;  // evaluated away from td0: the shift is not zero
  Mat6 cov = Mat6::Identity() * 1e-4;
  cov(1, 5) = cov(5, 1) = 1e-5;
  const Pose T01 = w.truth[0].pose().inverse() * w.truth[100].pose();
  const Vec3 omega0(0.3, -0.2, 0.5), omega1(-0.1, 0.4, 0.2);
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(10, 16);
  const std::vector<Factor> factors = {
      absolute_pose_td_factor(1, w.truth[100].pose().boxplus(Vec6::Constant(0.01)), cov, 0.0, td0, omega1),
      relative_pose_td_factor(0, 1, T01, cov, 0.0, td0, omega0, omega1),
      time_offset_prior_factor(td0, 0.02),
      linear_prior_factor(1, w.truth[100], A, Eigen::VectorXd::Random(10), 0.007),
  };
  using V = Eigen::VectorXd;
  for (const Factor& f : factors) {
    const LinearizedFactor lin = linearize(
        f, {0, 1}, [&](std::int64_t id) -> const GraphKeyframe& { return kfs[id]; }, test::kGravity, &td);
    ASSERT_EQ(lin.J.cols(), 31);
    const Eigen::MatrixXd numeric = test::numeric_jacobian<V>(
        [&](const V& d) { return test::factor_residual(f, test::perturbed(kfs, d), td + d[30]); },
        [](const V& x, const V& d) -> V { return x + d; }, V::Zero(31), 31, 1e-6);
    EXPECT_NEAR((lin.r - test::factor_residual(f, kfs, td)).norm(), 0.0, 1e-12);
    test::expect_jacobian_near("factor kind " + std::to_string(static_cast<int>(f.kind)), lin.J, numeric,
                               1e-5 * std::max(1.0, numeric.cwiseAbs().maxCoeff()));
  }
}

TEST(TimeOffsetFactors, AtTdZeroShiftTheyEqualThePlainPoseFactors) {
  const test::World w = test::make_world(1.0);
  const std::vector<GraphKeyframe> kfs = {GraphKeyframe::from(w.truth[0]), GraphKeyframe::from(w.truth[100])};
  const Mat6 cov = Mat6::Identity() * 1e-4;
  const Pose Tz = w.truth[100].pose().boxplus(Vec6::Constant(0.01));
  const Vec3 omega(0.3, -0.2, 0.5);
  EXPECT_LT((test::factor_residual(absolute_pose_td_factor(1, Tz, cov, 0, 0.01, omega), kfs, 0.01) -
             test::factor_residual(absolute_pose_factor(1, Tz, cov, 0), kfs))
                .norm(),
            1e-12);
  EXPECT_LT((test::factor_residual(relative_pose_td_factor(0, 1, Tz, cov, 0, 0.01, omega, omega), kfs, 0.01) -
             test::factor_residual(relative_pose_factor(0, 1, Tz, cov, 0), kfs))
                .norm(),
            1e-12);
}

// Worst position error of an IMU-rate trajectory against the truth at the IMU samples.
double worst_position_error(const test::World& w, const std::vector<StampedPose>& body) {
  double worst = 0;
  for (const StampedPose& p : body) worst = std::max(worst, (p.p - w.at(p.t).p).norm());
  return worst;
}

TEST(TimeOffset, BatchAndWindowRecoverTdFromAWrongStart) {
  const test::World w = test::moving_world(6.0);
  // 10 Hz fixes of the truth, stamped on a camera clock td = 15 ms behind the IMU clock, told σ 1 mm / 0.05°
  // (motion-capture class): the data must say much more about td than its 20 ms prior, or the estimate is pulled
  // towards the (wrong) start — with 1 cm / 0.5° fixes this world gives σ_td = 7.5 ms and td = 12.9 ms.
  const auto fixes = test::exact_fixes(w, 20, -kTrueTdNs, 1e-3, 0.05 * test::kDeg);
  GraphOptions o = test::test_options();
  o.coupling.td_s = 0.0;  // the wrong start
  o.estimate_td = true;
  const BatchOutput batch = run_batch(w.imu, fixes, o, w.truth[0], test::start_cov());
  ASSERT_TRUE(batch.ok) << batch.report.message;
  EXPECT_NEAR(batch.report.td_s, kTrueTd, 1e-4);
  EXPECT_GT(batch.report.td_sigma_s, 0.0);
  EXPECT_LT(batch.report.td_sigma_s, 3e-3);

  WindowOptions wo;
  wo.size = 5;
  const WindowOutput window = run_window(w.imu, fixes, o, wo, w.truth[0], test::start_cov());
  ASSERT_TRUE(window.ok) << window.message;
  ASSERT_EQ(window.td_s.size(), window.newest.size() - 1);
  EXPECT_NEAR(window.td_s.back(), kTrueTd, 1e-4);
  EXPECT_GT(window.td_sigma_s, 0.0);

  // The trajectory estimated from td0 = 0 is as good as the one given the true td; without estimation it is not.
  GraphOptions given = test::test_options();
  given.coupling.td_s = kTrueTd;
  const BatchOutput truth_td = run_batch(w.imu, fixes, given, w.truth[0], test::start_cov());
  GraphOptions wrong = test::test_options();
  const BatchOutput wrong_td = run_batch(w.imu, fixes, wrong, w.truth[0], test::start_cov());
  ASSERT_TRUE(truth_td.ok && wrong_td.ok);
  const double e_est = worst_position_error(w, batch.body), e_true = worst_position_error(w, truth_td.body),
               e_wrong = worst_position_error(w, wrong_td.body);
  EXPECT_LT(e_true, 1e-6);
  EXPECT_LT(e_est, 1e-3) << "given the true td: " << e_true;
  EXPECT_GT(e_wrong, 3 * e_est) << "estimated: " << e_est;
}

TEST(TimeOffset, OffByDefaultAndOptionsValidated) {
  GraphOptions o;
  EXPECT_FALSE(o.estimate_td);
  test::expect_options_validation<GraphOptions>({
      {"td_sigma_s", [](GraphOptions& g) { g.td_sigma_s = 0; }},
      {"td_bound_s", [](GraphOptions& g) { g.td_bound_s = -1; }},
  });
  EXPECT_THROW(time_offset_prior_factor(0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(linear_prior_factor(0, NavState{}, Eigen::MatrixXd::Identity(16, 16), Eigen::VectorXd::Zero(16)),
               std::invalid_argument);
}

}  // namespace
}  // namespace vinav

// The graph's Gauss-Markov bias model: the bias factor's residual and Jacobians, its random-walk limit, the
// preintegration against the SINS with decaying biases, and a noise-free batch with Gauss-Markov biases.
#include <gtest/gtest.h>

#include "graph_test_utils.h"
#include "test_utils.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/factors.h"

namespace vinav {
namespace {

using test::factor_residual;
using test::perturbed;

ProcessNoise gauss_markov_noise(double tau_g, double tau_a) {
  ProcessNoise q = test::test_noise();
  q.bg_tau = tau_g;
  q.ba_tau = tau_a;
  return q;
}

std::vector<GraphKeyframe> two_keyframes() {
  NavState a = test::some_state(0), b = test::some_state(700'000'000);
  b.bg = Vec3(0.012, -0.015, 0.004);
  b.ba = Vec3(0.04, 0.12, -0.05);
  return {GraphKeyframe::from(a), GraphKeyframe::from(b)};
}

Eigen::MatrixXd jacobian(const Factor& f, const std::vector<GraphKeyframe>& kfs) {
  return linearize(f, {0, 1}, [&](std::int64_t id) -> const GraphKeyframe& { return kfs[id]; }, test::kGravity).J;
}

TEST(BiasFactor, GaussMarkovResidualIsTheWhitenedDecayedDifference) {
  const double dt = 0.7, tau_g = 30.0, tau_a = 80.0;
  const ProcessNoise q = gauss_markov_noise(tau_g, tau_a);
  const auto kfs = two_keyframes();
  const Eigen::VectorXd r = factor_residual(bias_factor(0, 1, dt, q), kfs);
  const NavState a = kfs[0].state(), b = kfs[1].state();
  // Written out from the model: b_j − e^{−Δt/τ} b_i over σ_ss √(1 − e^{−2Δt/τ}), σ_ss² = q τ / 2.
  const double sg = std::sqrt(q.bg_var_rate * tau_g / 2 * (1 - std::exp(-2 * dt / tau_g)));
  const double sa = std::sqrt(q.ba_var_rate * tau_a / 2 * (1 - std::exp(-2 * dt / tau_a)));
  Vec6 expected;
  expected << (b.bg - std::exp(-dt / tau_g) * a.bg) / sg, (b.ba - std::exp(-dt / tau_a) * a.ba) / sa;
  EXPECT_LT((r - expected).norm(), 1e-9 * expected.norm()) << r.transpose() << "\n" << expected.transpose();
}

TEST(BiasFactor, GaussMarkovJacobiansMatchNumericOnes) {
  const ProcessNoise q = gauss_markov_noise(30.0, 80.0);
  const Factor f = bias_factor(0, 1, 0.7, q);
  const auto kfs = two_keyframes();
  using V = Eigen::VectorXd;
  const Eigen::MatrixXd numeric = test::numeric_jacobian<V>(
      [&](const V& d) { return factor_residual(f, perturbed(kfs, d)); },
      [](const V& x, const V& d) -> V { return x + d; }, V::Zero(30), 30, 1e-6);
  const Eigen::MatrixXd J = jacobian(f, kfs);
  test::expect_jacobian_near("gauss-markov bias factor", J, numeric, 1e-6 * numeric.cwiseAbs().maxCoeff());
  // The b_i columns carry the decay: −e^{−Δt/τ} times the b_j ones.
  EXPECT_NEAR(J(0, kBg) / J(0, kErrorDim + kBg), -std::exp(-0.7 / 30.0), 1e-12);
  EXPECT_NEAR(J(3, kBa) / J(3, kErrorDim + kBa), -std::exp(-0.7 / 80.0), 1e-12);
}

TEST(BiasFactor, LongCorrelationTimeTendsToTheRandomWalk) {
  const auto kfs = two_keyframes();
  const Factor walk = bias_factor(0, 1, 0.7, gauss_markov_noise(0.0, 0.0));
  const Factor slow = bias_factor(0, 1, 0.7, gauss_markov_noise(1e9, 1e9));
  const Eigen::VectorXd rw = factor_residual(walk, kfs), rs = factor_residual(slow, kfs);
  // e^{−Δt/τ} = 1 − 7e-10 and the variance (1 − e^{−2Δt/τ}) τ/2 = Δt (1 − 7e-10): equal to that order.
  EXPECT_LT((rw - rs).norm(), 1e-8 * rw.norm());
  EXPECT_LT((jacobian(walk, kfs) - jacobian(slow, kfs)).norm(), 1e-8 * jacobian(walk, kfs).norm());
  // A short τ is a different factor (the test above is not vacuous).
  EXPECT_GT((rw - factor_residual(bias_factor(0, 1, 0.7, gauss_markov_noise(5.0, 5.0)), kfs)).norm(), 1e-3 * rw.norm());
}

TEST(BiasFactor, RejectsANegativeCorrelationTime) {
  EXPECT_THROW(bias_factor(0, 1, 0.7, gauss_markov_noise(-1.0, 10.0)), std::invalid_argument);
}

TEST(Preintegration, GaussMarkovBiasesReproduceTheSins) {
  const auto imu = test::smooth_imu(400);  // 2 s
  const NavState x0 = test::some_state(imu.front().t);
  const ProcessNoise q = gauss_markov_noise(3.0, 5.0);  // short τ: the decay over 2 s is 49 % / 33 %
  SinsOptions gm;
  gm.gyro_bias_tau_s = q.bg_tau;
  gm.accel_bias_tau_s = q.ba_tau;
  const NavState ref = test::sins_truth(imu, x0, gm).back();
  const NavState x1 = preintegrate(imu, imu.front().t, imu.back().t, SinsOptions{}, q, x0.bg, x0.ba).predict(x0);
  EXPECT_LT((x1.p - ref.p).norm(), 1e-9);
  EXPECT_LT((x1.v - ref.v).norm(), 1e-9);
  EXPECT_LT(rotation_angle(x1.q, ref.q), 1e-9);
  EXPECT_LT((x1.bg - ref.bg).norm(), 1e-14);  // one e^{−T/τ} against 400 per-step factors: rounding only
  EXPECT_LT((x1.ba - ref.ba).norm(), 1e-14);
  // The random-walk preintegration over the same log is not that state (the decay matters here).
  const NavState rw = preintegrate(imu, imu.front().t, imu.back().t, SinsOptions{}, test::test_noise(), x0.bg, x0.ba)
                          .predict(x0);
  EXPECT_GT((rw.p - ref.p).norm(), 1e-3);
  // A SINS τ that is not the noise model's is a second bias model: refused.
  std::string why;
  EXPECT_FALSE(ImuPreintegration::IsSupported(gm, gauss_markov_noise(4.0, 5.0), &why));
  EXPECT_NE(why.find("tau"), std::string::npos) << why;
  EXPECT_TRUE(ImuPreintegration::IsSupported(gm, q, &why)) << why;
}

TEST(BatchSmoother, NoiseFreeGaussMarkovBiasesAreRecovered) {
  GraphOptions o = test::test_options();
  o.keyframe_period_s = 0.1;
  o.imu.gyro_bias_tau = 4.0;  // over 6 s the biases fall to 22 % (gyro) / 47 % (accel) of their start
  o.imu.accel_bias_tau = 8.0;
  const test::World w = test::make_world(6.0, o.bias_sins());
  ASSERT_LT(w.truth.back().bg.norm(), 0.3 * w.truth.front().bg.norm());
  const auto fixes = test::exact_fixes(w, 100);
  const BatchOutput out = run_batch(w.imu, fixes, o, w.truth[0], test::start_cov());
  ASSERT_TRUE(out.ok) << out.report.message;
  for (const NavState& x : out.keyframes) {
    const NavState& t = w.at(x.t);
    EXPECT_LT((x.p - t.p).norm(), 1e-7);
    EXPECT_LT((x.v - t.v).norm(), 1e-7);
    EXPECT_LT(rotation_angle(x.q, t.q), 1e-8);
    EXPECT_LT((x.bg - t.bg).norm(), 1e-8);
    EXPECT_LT((x.ba - t.ba).norm(), 1e-7);
  }
  double worst_body = 0;
  for (const StampedPose& p : out.body) worst_body = std::max(worst_body, (p.p - w.at(p.t).p).norm());
  EXPECT_LT(worst_body, 1e-7);
  // The same log solved as random walks is off: the model is what recovers the truth.
  GraphOptions rw = o;
  rw.imu.gyro_bias_tau = rw.imu.accel_bias_tau = 0;
  const BatchOutput wrong = run_batch(w.imu, fixes, rw, w.truth[0], test::start_cov());
  ASSERT_TRUE(wrong.ok) << wrong.report.message;
  double worst_bg = 0;
  for (const NavState& x : wrong.keyframes) worst_bg = std::max(worst_bg, (x.bg - w.at(x.t).bg).norm());
  EXPECT_GT(worst_bg, 1e-5);
}

}  // namespace
}  // namespace vinav

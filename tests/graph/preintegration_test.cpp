// IMU preintegration: reproduces the SINS noise-free, bias Jacobians against numeric ones, bias correction against
// re-integration, covariance against a Monte-Carlo of noisy logs, bad intervals.
#include "vinav/estimation/graph/preintegration.h"

#include <gtest/gtest.h>

#include "graph_test_utils.h"
#include "test_utils.h"

namespace vinav {
namespace {

using test::smooth_imu;

NavState run_sins(const Sins& sins, NavState x, const std::vector<ImuSample>& imu) {
  for (size_t k = 1; k < imu.size(); ++k) sins.step(x, imu[k - 1], imu[k]);
  return x;
}

TEST(Preintegration, NoiseFreeReproducesTheSins) {
  const auto imu = smooth_imu(400);  // 2 s at 200 Hz
  const NavState x0 = test::some_state(imu.front().t);
  for (bool coning : {true, false}) {
    SinsOptions o;
    o.coning_sculling = coning;
    const NavState ref = run_sins(Sins(o), x0, imu);
    const ImuPreintegration pre = preintegrate(imu, imu.front().t, imu.back().t, o, test::test_noise(), x0.bg, x0.ba);
    const NavState x1 = pre.predict(x0);
    EXPECT_EQ(x1.t, ref.t);
    // Bound: rounding of the gravity terms removed and re-added (|g| T² ≈ 40 m at 1e-16): far below 1e-9.
    EXPECT_LT((x1.p - ref.p).norm(), 1e-9) << coning;
    EXPECT_LT((x1.v - ref.v).norm(), 1e-9);
    EXPECT_LT(rotation_angle(x1.q, ref.q), 1e-9);
  }
}

TEST(Preintegration, InterpolatesAtStampsBetweenSamples) {
  const auto imu = smooth_imu(200);
  const Timestamp t0 = imu[3].t + 1'234'567, t1 = imu[150].t + 2'000'000;
  const ImuPreintegration pre = preintegrate(imu, t0, t1, SinsOptions{}, test::test_noise(), Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(pre.t_start(), t0);
  EXPECT_EQ(pre.t_end(), t1);
  EXPECT_NEAR(pre.dt(), (t1 - t0) * 1e-9, 1e-12);
  // Splitting the interval and composing the two predictions gives the same state, up to the discretisation of the
  // one step that the split cuts in two (coning/sculling and trapezoid over two sub-steps: 5e-9 m measured).
  const Timestamp tm = imu[77].t + 500'000;
  const NavState x0 = test::some_state(t0);
  const auto a = preintegrate(imu, t0, tm, SinsOptions{}, test::test_noise(), x0.bg, x0.ba);
  const auto b = preintegrate(imu, tm, t1, SinsOptions{}, test::test_noise(), x0.bg, x0.ba);
  const NavState direct = preintegrate(imu, t0, t1, SinsOptions{}, test::test_noise(), x0.bg, x0.ba).predict(x0);
  const NavState composed = b.predict(a.predict(x0));
  EXPECT_LT((direct.p - composed.p).norm(), 1e-7);
  EXPECT_LT(rotation_angle(direct.q, composed.q), 1e-9);
}

// The deltas [Δp, Δv, Δφ] re-integrated with biases b̂ + δb, as the error relative to the nominal deltas.
Eigen::VectorXd delta_error(const ImuPreintegration& nominal, const std::vector<ImuSample>& imu, const Vec3& bg,
                            const Vec3& ba) {
  const auto re = preintegrate(imu, imu.front().t, imu.back().t, SinsOptions{}, test::test_noise(), bg, ba);
  Eigen::VectorXd e(9);
  e << re.delta_p() - nominal.delta_p(), re.delta_v() - nominal.delta_v(),
      so3_log(nominal.delta_q().conjugate() * re.delta_q());
  return e;
}

TEST(Preintegration, BiasJacobiansMatchNumericOnes) {
  const auto imu = smooth_imu(200);
  const Vec3 bg(0.01, -0.02, 0.005), ba(0.05, 0.1, -0.08);
  const auto pre = preintegrate(imu, imu.front().t, imu.back().t, SinsOptions{}, test::test_noise(), bg, ba);
  using B = Eigen::VectorXd;
  const Eigen::MatrixXd numeric = test::numeric_jacobian<B>(
      [&](const B& b) { return delta_error(pre, imu, b.head<3>(), b.tail<3>()); },
      [](const B& b, const Eigen::VectorXd& d) -> B { return b + d; }, (B(6) << bg, ba).finished(), 6, 1e-5);
  test::expect_jacobian_near("bias jacobian", pre.bias_jacobian(), numeric, 1e-6);
  // The rotation does not depend on the accel bias.
  EXPECT_EQ((pre.bias_jacobian().block<3, 3>(6, 3).norm()), 0.0);
}

TEST(Preintegration, BiasCorrectionAgreesWithReintegration) {
  const auto imu = smooth_imu(200);
  const Vec3 bg(0.01, -0.02, 0.005), ba(0.05, 0.1, -0.08);
  const auto pre = preintegrate(imu, imu.front().t, imu.back().t, SinsOptions{}, test::test_noise(), bg, ba);
  for (double scale : {1e-4, 1e-3, 1e-2}) {
    const Vec3 dbg = scale * Vec3(1, -2, 0.5), dba = 10 * scale * Vec3(-1, 0.5, 2);
    Quat dq;
    Vec3 dv, dp;
    pre.corrected(bg + dbg, ba + dba, &dq, &dv, &dp);
    const auto re = preintegrate(imu, imu.front().t, imu.back().t, SinsOptions{}, test::test_noise(), bg + dbg, ba + dba);
    const double change = (re.delta_p() - pre.delta_p()).norm();
    const double err = (dp - re.delta_p()).norm();
    // First order: the error is second order in δb (about 2 % of the change at the largest step here).
    EXPECT_LT(err, 0.05 * change) << scale;
    EXPECT_LT((dv - re.delta_v()).norm(), 0.05 * (re.delta_v() - pre.delta_v()).norm()) << scale;
    EXPECT_LT(rotation_angle(dq, re.delta_q()), 0.05 * rotation_angle(pre.delta_q(), re.delta_q())) << scale;
  }
}

TEST(Preintegration, CovarianceMatchesMonteCarlo) {
  const auto clean = smooth_imu(200);  // 1 s
  const ProcessNoise q = test::test_noise();
  const auto nominal = preintegrate(clean, clean.front().t, clean.back().t, SinsOptions{}, q, Vec3::Zero(), Vec3::Zero());
  std::mt19937 rng(7);
  const int runs = 1500;
  Mat9 sample = Mat9::Zero();
  for (int r = 0; r < runs; ++r) {
    const auto imu = test::noisy(clean, std::sqrt(q.gyro_var_rate), std::sqrt(q.accel_var_rate), 200.0, rng);
    const Eigen::VectorXd e = delta_error(nominal, imu, Vec3::Zero(), Vec3::Zero());
    sample += e * e.transpose();
  }
  sample /= runs;
  const Mat9 P = nominal.covariance();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(sample(i, i) / P(i, i), 1.0, 0.15) << "diagonal " << i;
  // Whitened by P, the sample covariance has trace 9 (each whitened axis variance 1).
  const Eigen::LLT<Mat9> llt(P);
  const Mat9 Linv = llt.matrixL().solve(Mat9::Identity());
  EXPECT_NEAR((Linv * sample * Linv.transpose()).trace() / 9.0, 1.0, 0.1);
}

TEST(Preintegration, RejectsUncoveredIntervalsAndUnsupportedModels) {
  const auto imu = smooth_imu(20);
  const SinsOptions o;
  const ProcessNoise q = test::test_noise();
  EXPECT_THROW(preintegrate(imu, imu.front().t - 1, imu.back().t, o, q, Vec3::Zero(), Vec3::Zero()),
               std::invalid_argument);
  EXPECT_THROW(preintegrate(imu, imu.front().t, imu.back().t + 1, o, q, Vec3::Zero(), Vec3::Zero()),
               std::invalid_argument);
  EXPECT_THROW(preintegrate(imu, imu[5].t, imu[5].t, o, q, Vec3::Zero(), Vec3::Zero()), std::invalid_argument);
  std::string why;
  EXPECT_TRUE(ImuPreintegration::IsSupported(o, q, &why));
  SinsOptions earth = o;
  earth.earth_rate = true;
  EXPECT_FALSE(ImuPreintegration::IsSupported(earth, q, &why));
  EXPECT_NE(why.find("earth_rate"), std::string::npos);
  ProcessNoise gm = q;
  gm.bg_tau = 100;  // Gauss-Markov biases are modelled (bias_model_test.cpp)
  EXPECT_TRUE(ImuPreintegration::IsSupported(o, gm, &why)) << why;
}

}  // namespace
}  // namespace vinav

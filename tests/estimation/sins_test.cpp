// SINS: stationary with injected biases vs the error equations, constant-rate rotation, classical coning,
// a circular trajectory, and the one-step transition Φ against numeric Jacobians.
#include "vinav/estimation/sins.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_utils.h"
#include "imu_test_constants.h"

namespace vinav {
namespace {

using test::kG;
using test::kStep;


TEST(Sins, StationaryLevelHoldsStillWithoutBias) {
  Sins sins;
  NavState x;
  ImuSample a{0, Vec3::Zero(), Vec3(0, 0, kG)};
  for (int k = 1; k <= 2000; ++k) {
    ImuSample b{k * kStep, Vec3::Zero(), Vec3(0, 0, kG)};
    sins.step(x, a, b);
    a = b;
  }
  EXPECT_LT(x.p.norm(), 1e-9);
  EXPECT_LT(x.v.norm(), 1e-9);
  EXPECT_LT(so3_log(x.q).norm(), 1e-12);
}

TEST(Sins, StationaryErrorsFollowTheErrorEquations) {
  // Level and still, with gyro bias bg and accel bias ba the filter does not know. Error equations (small angle):
  //   φ = bg t,  δv = ba t − (g/2) [e_z]× bg t²,  δp = ba t²/2 − (g/6) [e_z]× bg t³.
  const Vec3 bg(2e-5, -3e-5, 1e-5), ba(0.01, -0.02, 0.005);
  Sins sins;
  NavState x;
  ImuSample a{0, bg, Vec3(0, 0, kG) + ba};
  const int n = 2000;  // 10 s
  for (int k = 1; k <= n; ++k) {
    ImuSample b{k * kStep, bg, Vec3(0, 0, kG) + ba};
    sins.step(x, a, b);
    a = b;
  }
  const double t = n * kStep * 1e-9;
  const Mat3 Kz = skew(Vec3::UnitZ());
  const Vec3 phi = bg * t;
  const Vec3 dv = ba * t - 0.5 * kG * Kz * bg * t * t;
  const Vec3 dp = 0.5 * ba * t * t - kG / 6.0 * Kz * bg * t * t * t;
  EXPECT_LT((so3_log(x.q) - phi).norm(), 1e-9);
  EXPECT_LT((x.v - dv).norm(), 2e-3 * dv.norm());
  EXPECT_LT((x.p - dp).norm(), 2e-3 * dp.norm());
}

// A body held still in W while spinning at a constant rate: specific force rotates in the body.
TEST(Sins, ConstantRateRotationIsExact) {
  const Vec3 w(0.3, -0.2, 0.5);
  const Quat q0 = so3_exp(Vec3(0.1, 0.2, -0.3));
  auto q_at = [&](double t) { return q0 * so3_exp(w * t); };
  auto sample = [&](Timestamp t) {
    return ImuSample{t, w, q_at(t * 1e-9).conjugate() * Vec3(0, 0, kG)};
  };
  Sins sins;
  NavState x;
  x.q = q0;
  ImuSample a = sample(0);
  const int n = 2000;
  for (int k = 1; k <= n; ++k) {
    const ImuSample b = sample(k * kStep);
    sins.step(x, a, b);
    a = b;
  }
  EXPECT_LT(rotation_angle(x.q, q_at(n * kStep * 1e-9)), 1e-11);
  EXPECT_LT(x.p.norm(), 4e-4);  // measured 2.9e-4 m: the linear model of the rotating specific force, 10 s
}

// Classical coning: q(t) = [cos(α/2), sin(α/2)(0, cos Ωt, sin Ωt)], ω = (−2Ω sin²(α/2), −Ω sin α sin Ωt, Ω sin α cos Ωt).
double coning_error(bool coning, double alpha, double omega, Timestamp step, double seconds) {
  auto q_at = [&](double t) {
    return Quat(std::cos(alpha / 2), 0, std::sin(alpha / 2) * std::cos(omega * t),
                std::sin(alpha / 2) * std::sin(omega * t));
  };
  auto w_at = [&](double t) {
    return Vec3(-2 * omega * std::pow(std::sin(alpha / 2), 2), -omega * std::sin(alpha) * std::sin(omega * t),
                omega * std::sin(alpha) * std::cos(omega * t));
  };
  SinsOptions o;
  o.coning_sculling = coning;
  Sins sins(o);
  NavState x;
  x.q = q_at(0);
  ImuSample a{0, w_at(0), Vec3(0, 0, kG)};
  const int steps = static_cast<int>(std::llround(seconds * 1e9 / step));
  for (int k = 1; k <= steps; ++k) {
    ImuSample b{k * step, w_at(k * step * 1e-9), Vec3(0, 0, kG)};
    sins.step(x, a, b);
    a = b;
  }
  return rotation_angle(x.q, q_at(steps * step * 1e-9));
}

TEST(Sins, ClassicalConingAgainstAnalyticSolution) {
  const double alpha = 0.05, omega = 2 * M_PI * 5.0;  // 5 Hz coning, 2.9 deg half-angle, 10 s
  const double with = coning_error(true, alpha, omega, kStep, 10.0);
  const double without = coning_error(false, alpha, omega, kStep, 10.0);
  const double with_fast = coning_error(true, alpha, omega, kStep / 10, 10.0);
  // The samples are angular *rates* at instants, modelled linear between samples. For that model the coning term
  // h²/12 ω_a×ω_b is exact; for a sinusoidal rate the trapezoid's own curvature error rectifies into an equal
  // drift, so the term removes half of the plain trapezoid's pseudo-coning drift (measured 1.61e-3 vs 3.22e-3 rad
  // after 10 s at 200 Hz) and the rest falls as h² (second-order algorithm).
  EXPECT_LT(with, 0.55 * without);
  EXPECT_GT(with, 0.45 * without);
  EXPECT_NEAR(with / with_fast, 100.0, 5.0);
  EXPECT_LT(with, 2e-3);
}

TEST(Sins, CircularTrajectoryReproduced) {
  // Level circle of radius r at rate Ω, body x along the velocity: ω_b = (0, 0, Ω), f_b = (0, rΩ², g) constant.
  const double r = 2.0, W = 0.5;
  const double T = 2 * M_PI / W;  // one lap, 12.57 s
  const int n = static_cast<int>(std::round(T / (kStep * 1e-9)));
  auto run = [&](bool compensate) {
    SinsOptions o;
    o.coning_sculling = compensate;
    Sins sins(o);
    NavState x;
    x.p = Vec3(r, 0, 0);
    x.v = Vec3(0, r * W, 0);
    x.q = so3_exp(Vec3(0, 0, M_PI / 2));
    ImuSample a{0, Vec3(0, 0, W), Vec3(0, r * W * W, kG)};
    for (int k = 1; k <= n; ++k) {
      ImuSample b{k * kStep, a.gyro, a.accel};
      sins.step(x, a, b);
      a = b;
    }
    const double t = n * kStep * 1e-9;
    return (x.p - Vec3(r * std::cos(W * t), r * std::sin(W * t), 0)).norm();
  };
  const double err = run(true), err_plain = run(false);
  EXPECT_LT(err, 1e-4);  // 0.1 mm after a 12.6 m lap
  EXPECT_GT(err_plain, 10 * err);
}

NavState random_state(std::mt19937& rng) {
  std::normal_distribution<double> n;
  NavState x;
  x.q = so3_exp(Vec3(n(rng), n(rng), n(rng)));
  x.v = Vec3(n(rng), n(rng), n(rng));
  x.p = Vec3(n(rng), n(rng), n(rng));
  x.bg = 0.01 * Vec3(n(rng), n(rng), n(rng));
  x.ba = 0.1 * Vec3(n(rng), n(rng), n(rng));
  return x;
}

void check_phi(const SinsOptions& o, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  Sins sins(o);
  const NavState x0 = random_state(rng);
  const ImuSample a{0, Vec3(n(rng), n(rng), n(rng)), Vec3(n(rng), n(rng), kG + n(rng))};
  const ImuSample b{kStep, Vec3(n(rng), n(rng), n(rng)), Vec3(n(rng), n(rng), kG + n(rng))};
  PhiStep phi;
  NavState x1 = x0;
  sins.step(x1, a, b, &phi);
  std::function<Eigen::VectorXd(const NavState&)> f = [&](const NavState& xs) -> Eigen::VectorXd {
    NavState y = xs;
    sins.step(y, a, b);
    return x1.boxminus(y);
  };
  std::function<NavState(const NavState&, const Eigen::VectorXd&)> plus = [](const NavState& xs,
                                                                             const Eigen::VectorXd& d) {
    return xs.boxplus(d);
  };
  const Eigen::MatrixXd J = test::numeric_jacobian<NavState>(f, plus, x0, 15, 1e-6);
  test::expect_jacobian_near("Phi", phi.matrix(), J, 1e-6);
  // The structured product equals the dense one.
  Mat15 X = Mat15::Random(), Y = X;
  phi.apply_left(X);
  EXPECT_LT((X - phi.matrix() * Y).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Sins, PhiMatchesNumericJacobian) { check_phi(SinsOptions{}, 1); }

TEST(Sins, PhiMatchesNumericJacobianWithEarthRateAndGaussMarkov) {
  SinsOptions o;
  o.earth_rate = true;
  o.latitude_deg = 47.4;
  o.heading_deg = 30;
  o.gyro_bias_tau_s = 50;
  o.accel_bias_tau_s = 20;
  check_phi(o, 2);
}

TEST(Sins, NavStateBoxPlusMinusRoundTrip) {
  std::mt19937 rng(5);
  const NavState a = random_state(rng), b = random_state(rng);
  const Vec15 d = a.boxminus(b);
  const NavState c = a.boxplus(d);
  EXPECT_LT(a.boxminus(c).cwiseAbs().maxCoeff() - d.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(c.boxminus(b).norm(), 1e-12);
}

TEST(Sins, NormalGravityAndEarthRate) {
  EXPECT_NEAR(normal_gravity(0, 0), 9.7803253359, 1e-9);
  EXPECT_NEAR(normal_gravity(90, 0), 9.8321849378, 1e-6);
  EXPECT_NEAR(normal_gravity(45, 1000) - normal_gravity(45, 0), -3.086e-3, 1e-9);
  SinsOptions o;
  EXPECT_EQ(earth_rate_in_world(o).norm(), 0.0);
  o.earth_rate = true;
  o.latitude_deg = 90;
  EXPECT_NEAR(earth_rate_in_world(o).z(), 7.292115e-5, 1e-12);
  std::string err;
  o.latitude_deg = 91;
  EXPECT_FALSE(o.IsValid(&err));
}

}  // namespace
}  // namespace vinav

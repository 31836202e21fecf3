// Error-state filter: accumulated Φ/Q, reset Jacobian, Joseph update PD, robust rules, fading off ≡ EKF.
#include "vinav/estimation/filter.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <limits>
#include <random>

#include "test_utils.h"
#include "vinav/estimation/chi2.h"
#include "vinav/estimation/coupling.h"
#include "imu_test_constants.h"

namespace vinav {
namespace {

using test::kG;
using test::kStep;

ImuSample level(Timestamp t) { return ImuSample{t, Vec3::Zero(), Vec3(0, 0, kG)}; }

Mat15 initial_P() {
  Vec15 s;
  s << Vec3::Constant(0.01), Vec3::Constant(0.05), Vec3::Constant(0.01), Vec3::Constant(1e-3), Vec3::Constant(0.05);
  return s.cwiseAbs2().asDiagonal();
}

TEST(Filter, AccumulatedTransitionIsTheProductOfSteps) {
  FilterOptions o;
  ErrorStateFilter f(o);
  std::mt19937 rng(1);
  std::normal_distribution<double> n;
  NavState x0;
  x0.v = Vec3(0.3, -0.1, 0.2);
  f.initialize(x0, initial_P(), level(0));
  Sins sins(o.sins);
  NavState x = f.state();
  ImuSample a = level(0);
  Mat15 Phi = Mat15::Identity(), Q = Mat15::Zero();
  const ProcessNoise noise = ProcessNoise::from(o.imu);
  for (int k = 1; k <= 50; ++k) {
    ImuSample b{k * kStep, 0.1 * Vec3(n(rng), n(rng), n(rng)), Vec3(n(rng), n(rng), kG + n(rng))};
    PhiStep step;
    sins.step(x, a, b, &step);
    Phi = step.matrix() * Phi;
    Q = step.matrix() * Q * step.matrix().transpose();
    noise.add_step(step.h, Q);
    f.propagate(b);
    a = b;
  }
  EXPECT_LT((f.accumulated_phi() - Phi).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((f.accumulated_q() - Q).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(f.state().boxminus(x).norm(), 1e-12);
  const Mat15 P = f.covariance();
  EXPECT_LT((P - (Phi * initial_P() * Phi.transpose() + Q)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Filter, ResetJacobianMatchesNumeric) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n;
  NavState x;
  x.q = so3_exp(Vec3(0.3, -0.5, 1.0));
  Eigen::VectorXd a(21);
  for (int i = 0; i < 21; ++i) a[i] = 0.1 * n(rng);
  // Error after the reset as a function of the error before it, at the injected dx (state + one clone).
  const Pose clone(so3_exp(Vec3(0.2, 0.1, -0.4)), Vec3(1, 2, 3));
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> f = [&](const Eigen::VectorXd& e) -> Eigen::VectorXd {
    Eigen::VectorXd out(21);
    out.head<15>() = x.boxplus(a.head<15>()).boxminus(x.boxplus(e.head<15>()));
    out.tail<6>() = clone.boxplus(a.tail<6>()).boxminus(clone.boxplus(e.tail<6>()));
    return out;
  };
  std::function<Eigen::VectorXd(const Eigen::VectorXd&, const Eigen::VectorXd&)> plus =
      [](const Eigen::VectorXd& v, const Eigen::VectorXd& d) -> Eigen::VectorXd { return v + d; };
  const Eigen::MatrixXd J = test::numeric_jacobian<Eigen::VectorXd>(f, plus, a, 21, 1e-6);
  test::expect_jacobian_near("reset", StateCovariance::reset_jacobian(a), J, 1e-6);
}

TEST(Filter, JosephUpdateKeepsPositiveDefinite) {
  // An ill-conditioned P and very precise, repeated, suboptimally weighted measurements.
  std::mt19937 rng(3);
  std::normal_distribution<double> n;
  Mat15 A = Mat15::Random();
  Mat15 P0 = A * A.transpose() * 1e-6 + Mat15::Identity() * 1e-14;
  P0(0, 0) += 1e4;
  StateCovariance cov;
  cov.reset(P0);
  for (int k = 0; k < 200; ++k) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Random(6, 15);
    Eigen::MatrixXd R = Eigen::MatrixXd::Identity(6, 6) * 1e-12;
    Eigen::MatrixXd S = H * cov.matrix() * H.transpose() + R;
    Eigen::VectorXd r(6);
    for (int i = 0; i < 6; ++i) r[i] = n(rng) * 1e-6;
    // Huber-like inflated R (4×), gain from the matching S.
    cov.joseph_update(r, H, R * 4.0, S + R * 3.0);
    ASSERT_EQ(cov.symmetrize_and_check(), EpochReport::CovarianceStatus::Ok) << "epoch " << k;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov.matrix());
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  // A matrix with a negative eigenvalue is reported, not hidden.
  StateCovariance bad;
  Mat15 B = Mat15::Identity();
  B(3, 3) = -1;
  bad.reset(B);
  EXPECT_EQ(bad.symmetrize_and_check(), EpochReport::CovarianceStatus::NotPositiveDefinite);
  // A fresh clone's covariance is singular by construction: semi-definite is accepted, to rounding.
  StateCovariance cloned;
  cloned.reset(Mat15::Identity() * 0.01);
  cloned.add_clone();
  EXPECT_EQ(cloned.symmetrize_and_check(), EpochReport::CovarianceStatus::Ok);
  B(3, 3) = -1e-6;  // a small but real negative variance is still refused
  bad.reset(B);
  EXPECT_EQ(bad.symmetrize_and_check(), EpochReport::CovarianceStatus::NotPositiveDefinite);
  B(3, 3) = std::nan("");
  bad.reset(B);
  EXPECT_EQ(bad.symmetrize_and_check(), EpochReport::CovarianceStatus::NotFinite);
}

// A still, level filter fed position fixes; returns the epoch report of a fix displaced by `offset`.
struct StillRig {
  explicit StillRig(FilterOptions o) : f(o) { f.initialize(NavState{}, initial_P(), level(0)); }
  EpochReport fix(const Vec3& offset, int steps = 20) {
    for (int i = 0; i < steps; ++i) f.propagate(level(t += kStep));
    Mat6 cov = Mat6::Identity() * 1e-4;
    return f.update(absolute_pose_measurement(f.state(), f.error_dim(), Pose(Quat::Identity(), offset), cov));
  }
  ErrorStateFilter f;
  Timestamp t = 0;
};

TEST(Filter, RobustRules) {
  FilterOptions o;  // Huber mode by default
  StillRig rig(o);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(rig.fix(Vec3::Zero()).outcome, EpochReport::Outcome::Applied);
  // Moderate outlier: NIS between χ²(6, .99) and χ²(6, 1 - 1e-9) -> applied with the Huber weight √(c / NIS).
  const double c = chi2_quantile(0.99, 6), g = chi2_quantile(1 - 1e-9, 6);
  EpochReport moderate;  // find an offset in the band by scanning
  for (double d = 0.02; d < 1.0; d += 0.005) {
    StillRig r2(o);
    for (int i = 0; i < 5; ++i) r2.fix(Vec3::Zero());
    moderate = r2.fix(Vec3(d, 0, 0));
    if (moderate.nis > c && moderate.nis < g) break;
  }
  ASSERT_GT(moderate.nis, c);
  ASSERT_LT(moderate.nis, g);
  EXPECT_EQ(moderate.outcome, EpochReport::Outcome::HuberWeighted);
  EXPECT_NEAR(moderate.weight, std::sqrt(c / moderate.nis), 1e-12);
  {  // the redescending weight c / NIS on the same epoch
    FilterOptions od = o;
    od.robust.weight = RobustOptions::Weight::Redescending;
    for (double d = 0.02; d < 1.0; d += 0.005) {
      StillRig r3(od);
      for (int i = 0; i < 5; ++i) r3.fix(Vec3::Zero());
      const EpochReport e = r3.fix(Vec3(d, 0, 0));
      if (e.nis > c && e.nis < g) {
        EXPECT_EQ(e.outcome, EpochReport::Outcome::HuberWeighted);
        EXPECT_NEAR(e.weight, c / e.nis, 1e-12);
        EXPECT_LT(e.weight, std::sqrt(c / e.nis));
        break;
      }
    }
  }
  // Gross outliers: the first is rejected; the next one (also gross) means the model is wrong: it and every following
  // epoch are applied with weight 1 until one is consistent (NIS <= c) again.
  const EpochReport r1 = rig.fix(Vec3(5, 0, 0));
  EXPECT_GT(r1.nis, g);
  EXPECT_EQ(r1.outcome, EpochReport::Outcome::Rejected);
  EXPECT_TRUE(r1.gated());
  EXPECT_NEAR(rig.f.state().p.norm(), 0.0, 1e-3);  // rejected: state untouched
  const EpochReport r2 = rig.fix(Vec3(5, 0, 0));
  EXPECT_EQ(r2.outcome, EpochReport::Outcome::Applied);
  EXPECT_EQ(r2.weight, 1.0);
  EXPECT_GT(rig.f.state().p.x(), 0.001);
  {  // without the mismatch rule, the second gross epoch gets its Huber weight instead
    FilterOptions on = o;
    on.robust.gross_twice_is_mismatch = false;
    StillRig r4(on);
    r4.fix(Vec3::Zero());
    EXPECT_EQ(r4.fix(Vec3(5, 0, 0)).outcome, EpochReport::Outcome::Rejected);
    const EpochReport w = r4.fix(Vec3(5, 0, 0));
    EXPECT_EQ(w.outcome, EpochReport::Outcome::HuberWeighted);
    EXPECT_LT(w.weight, 1.0);
  }
  {  // after a consistent epoch the rule is back to normal: a new gross epoch is rejected
    StillRig r5(o);
    r5.fix(Vec3::Zero());
    r5.fix(Vec3(5, 0, 0));
    r5.fix(Vec3(5, 0, 0));
    bool consistent = false;
    for (int i = 0; i < 300 && !consistent; ++i) consistent = r5.fix(Vec3(5, 0, 0)).nis <= c;
    ASSERT_TRUE(consistent);
    EXPECT_EQ(r5.fix(Vec3(-5, 0, 0)).outcome, EpochReport::Outcome::Rejected);
  }
  // Hard gate rejects both; Off applies both unweighted.
  o.robust.mode = RobustOptions::Mode::HardGate;
  StillRig hard(o);
  hard.fix(Vec3::Zero());
  EXPECT_EQ(hard.fix(Vec3(5, 0, 0)).outcome, EpochReport::Outcome::Rejected);
  EXPECT_EQ(hard.fix(Vec3(5, 0, 0)).outcome, EpochReport::Outcome::Rejected);
  o.robust.mode = RobustOptions::Mode::Off;
  StillRig off(o);
  off.fix(Vec3::Zero());
  const EpochReport applied = off.fix(Vec3(5, 0, 0));
  EXPECT_EQ(applied.outcome, EpochReport::Outcome::Applied);
  EXPECT_EQ(applied.weight, 1.0);
}

TEST(Filter, AGrossEpochAfterALongCoastIsWeightedNotRejected) {
  FilterOptions o;  // Huber mode, no_rejection_after_coast_s = 2 by default
  ASSERT_EQ(o.robust.no_rejection_after_coast_s, 2.0);
  const int steps_per_s = static_cast<int>(std::llround(1e9 / kStep));
  StillRig rig(o);
  for (int i = 0; i < 5; ++i) rig.fix(Vec3::Zero());
  // 3 s without a measurement (an outage), then a gross epoch: the measurement that bridges it is kept, weighted.
  const EpochReport bridge = rig.fix(Vec3(5, 0, 0), 3 * steps_per_s);
  EXPECT_EQ(bridge.outcome, EpochReport::Outcome::HuberWeighted) << "NIS " << bridge.nis;
  EXPECT_GT(bridge.nis, chi2_quantile(1 - 1e-9, 6));
  EXPECT_GT(rig.f.state().p.x(), 0.1);
  // 1 s after it (not a long coast) a gross epoch is rejected as before.
  EXPECT_EQ(rig.fix(Vec3(-5, 0, 0), steps_per_s).outcome, EpochReport::Outcome::Rejected);
  // Off (0): rejected after the coast too.
  o.robust.no_rejection_after_coast_s = 0;
  StillRig off(o);
  for (int i = 0; i < 5; ++i) off.fix(Vec3::Zero());
  EXPECT_EQ(off.fix(Vec3(5, 0, 0), 3 * steps_per_s).outcome, EpochReport::Outcome::Rejected);
}

// The position seen from the body, z = Rᵀ p: nonlinear in the attitude (H_φ = [R̂ᵀ p]×, H_p = R̂ᵀ).
LinearMeasurement body_position(const NavState& x, const Vec3& z, double sigma) {
  const Mat3 Rt = x.q.toRotationMatrix().transpose();
  LinearMeasurement m;
  m.r = z - Rt * x.p;
  m.H = Eigen::MatrixXd::Zero(3, 15);
  m.H.block<3, 3>(0, kDp) = Rt;
  m.H.block<3, 3>(0, kPhi) = skew(Rt * x.p);
  m.R = Eigen::MatrixXd::Identity(3, 3) * sigma * sigma;
  return m;
}

TEST(Filter, IteratedUpdateSolvesTheEpochsNonlinearProblem) {
  // The prior knows the position (σ 1 µm) and not the heading (σ 1 rad); a precise (σ 1 µm) view of the position
  // from the body, taken 30° off in heading. The EKF's one step from the prediction stops at 0.50 rad (tan⁻¹ is
  // linearised at 0); the iterated update re-linearises until the view is explained: 30°.
  const double yaw = 30.0 * M_PI / 180.0;
  NavState x0;
  x0.p = Vec3(2, 0, 0);
  Vec15 s;
  s << Vec3::Constant(1e-6), Vec3::Constant(0.05), Vec3::Constant(1.0), Vec3::Constant(1e-3), Vec3::Constant(0.05);
  const Mat15 P0 = s.cwiseAbs2().asDiagonal();
  const Vec3 z = so3_exp(Vec3(0, 0, yaw)).toRotationMatrix().transpose() * x0.p;
  const MeasurementModel model = [&](const NavState& x, const std::vector<StampedPose>&) {
    return body_position(x, z, 1e-6);
  };
  auto heading_after = [&](int max_iterations, const MeasurementModel& with, int* linearisations) {
    FilterOptions o;
    o.robust.mode = RobustOptions::Mode::Off;
    o.max_iterations = max_iterations;
    ErrorStateFilter f(o);
    f.initialize(x0, P0, level(0));
    const EpochReport rep = f.update(body_position(f.state(), z, 1e-6), with);
    EXPECT_EQ(rep.covariance, EpochReport::CovarianceStatus::Ok);
    *linearisations = rep.linearisations;
    return so3_log(f.state().q).z();
  };
  int n_ekf = 0, n_no_model = 0, n_iterated = 0, n_not_finite = 0;
  const double ekf = heading_after(1, model, &n_ekf);
  EXPECT_NEAR(ekf, 0.5, 1e-3);  // the linear step: 2 φ = 1 m of sideways view at 2 m
  EXPECT_EQ(n_ekf, 1);
  EXPECT_EQ(heading_after(10, {}, &n_no_model), ekf) << "without its model a measurement is not iterated";
  EXPECT_EQ(n_no_model, 1);
  EXPECT_NEAR(heading_after(10, model, &n_iterated), yaw, 1e-5);
  EXPECT_GT(n_iterated, 2);
  EXPECT_LE(n_iterated, 10);

  // A model that cannot linearise at the updated estimate (non-finite) leaves the EKF's step as it is.
  const MeasurementModel not_finite = [&](const NavState& x, const std::vector<StampedPose>&) {
    LinearMeasurement m = body_position(x, z, 1e-6);
    m.r[0] = std::numeric_limits<double>::quiet_NaN();
    return m;
  };
  EXPECT_EQ(heading_after(10, not_finite, &n_not_finite), ekf);
  EXPECT_EQ(n_not_finite, 1);
}

TEST(Filter, IteratedUpdateOfALinearMeasurementIsTheEkf) {
  // A position fix is linear in the error state: the second linearisation changes nothing, the result is the EKF's.
  FilterOptions o;
  o.robust.mode = RobustOptions::Mode::Off;
  NavState x0;
  x0.v = Vec3(0.5, 0, 0);
  const Vec3 fix(0.03, -0.02, 0.01);
  auto position_fix = [&](const NavState& x) {
    LinearMeasurement m;
    m.r = fix - x.p;
    m.H = Eigen::MatrixXd::Zero(3, 15);
    m.H.block<3, 3>(0, kDp).setIdentity();
    m.R = Eigen::MatrixXd::Identity(3, 3) * 1e-4;
    return m;
  };
  NavState after[2];
  Mat15 P_after[2];
  for (int i = 0; i < 2; ++i) {
    o.max_iterations = i == 0 ? 1 : 5;
    ErrorStateFilter f(o);
    f.initialize(x0, initial_P(), level(0));
    for (int k = 1; k <= 40; ++k) f.propagate(ImuSample{k * kStep, Vec3(0.01, 0.02, -0.03), Vec3(0.1, 0, kG)});
    const EpochReport rep = f.update(position_fix(f.state()), [&](const NavState& x, const std::vector<StampedPose>&) {
      return position_fix(x);
    });
    EXPECT_EQ(rep.linearisations, i == 0 ? 1 : 2);
    after[i] = f.state();
    P_after[i] = f.covariance();
  }
  EXPECT_LT(after[0].boxminus(after[1]).norm(), 1e-12);
  EXPECT_LT((P_after[0] - P_after[1]).norm(), 1e-12);
}

TEST(Filter, ReportsTheSigmasBeforeAndAfterTheUpdate) {
  FilterOptions o;
  o.robust.mode = RobustOptions::Mode::Off;
  ErrorStateFilter f(o);
  NavState x0;
  f.initialize(x0, initial_P(), level(0));
  for (int k = 1; k <= 40; ++k) f.propagate(level(k * kStep));
  const Vec15 prior = f.covariance().diagonal().cwiseSqrt();
  const EpochReport rep =
      f.update(absolute_pose_measurement(f.state(), 15, f.state().pose(), Mat6::Identity() * 1e-4));
  EXPECT_LT((rep.prior_sigmas - prior).norm(), 1e-12);
  // Position x: 1.43 cm before, against a 1 cm fix: about 1.43 · 1 / √(1.43² + 1) = 0.82 cm after.
  EXPECT_NEAR(rep.sigmas[0], rep.prior_sigmas[0] * 0.01 / std::hypot(rep.prior_sigmas[0], 0.01), 1e-4);
  for (int k = 41; k <= 80; ++k) f.propagate(level(k * kStep));
  const EpochReport coast = f.coast();
  EXPECT_EQ(coast.prior_sigmas, coast.sigmas);
}

TEST(Filter, FadingOffIsThePlainEkf) {
  // One epoch by hand: P⁻ = Φ P Φᵀ + Q, K = P⁻Hᵀ S⁻¹, Joseph, injection.
  FilterOptions o;
  o.robust.mode = RobustOptions::Mode::Off;
  ErrorStateFilter f(o);
  NavState x0;
  x0.v = Vec3(0.5, 0, 0);
  f.initialize(x0, initial_P(), level(0));
  for (int k = 1; k <= 40; ++k) f.propagate(ImuSample{k * kStep, Vec3(0.01, 0.02, -0.03), Vec3(0.1, 0, kG)});
  const Mat15 Pm = f.covariance();
  const NavState xm = f.state();
  const Pose z(so3_exp(Vec3(0.01, -0.02, 0.005)), xm.p + Vec3(0.02, -0.01, 0.03));
  const Mat6 R = Mat6::Identity() * 1e-4;
  const LinearMeasurement m = absolute_pose_measurement(xm, 15, z, R);
  const Eigen::MatrixXd S = m.H * Pm * m.H.transpose() + m.R;
  const Eigen::MatrixXd K = Pm * m.H.transpose() * S.inverse();
  const Eigen::VectorXd dx = K * m.r;
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(15, 15) - K * m.H;
  Eigen::MatrixXd P = IKH * Pm * IKH.transpose() + K * m.R * K.transpose();
  const Eigen::MatrixXd G = StateCovariance::reset_jacobian(dx);
  P = G * P * G.transpose();
  const EpochReport rep = f.update(m);
  EXPECT_NEAR(rep.nis, m.r.dot(S.inverse() * m.r), 1e-9);
  EXPECT_EQ(rep.lambdas, Eigen::Vector3d::Ones());
  EXPECT_LT(f.state().boxminus(xm.boxplus(dx)).norm(), 1e-12);
  EXPECT_LT((f.posterior().matrix() - P).cwiseAbs().maxCoeff(), 1e-14);

  // Single fading clamped to λ_max = 1 runs the same code to the same numbers.
  auto run = [](FadingOptions::Mode mode, double lambda_max) {
    FilterOptions fo;
    fo.fading.mode = mode;
    fo.fading.lambda_max = lambda_max;
    ErrorStateFilter flt(fo);
    flt.initialize(NavState{}, initial_P(), level(0));
    Timestamp t = 0;
    std::mt19937 rng(9);
    std::normal_distribution<double> n;
    for (int e = 0; e < 10; ++e) {
      for (int i = 0; i < 40; ++i) flt.propagate(ImuSample{t += kStep, 0.01 * Vec3(n(rng), n(rng), n(rng)),
                                                           Vec3(n(rng), n(rng), kG + n(rng))});
      flt.update(absolute_pose_measurement(flt.state(), 15, Pose(Quat::Identity(), Vec3(0.1 * e, 0, 0)),
                                           Mat6::Identity() * 1e-4));
    }
    return flt.state();
  };
  const NavState a = run(FadingOptions::Mode::Off, 10), b = run(FadingOptions::Mode::Single, 1.0);
  const NavState c = run(FadingOptions::Mode::Single, 10);
  EXPECT_EQ(a.boxminus(b).norm(), 0.0);
  EXPECT_GT(a.boxminus(c).norm(), 0.0);  // with room to fade, this sequence (a 10 cm/s ramp) does fade
}

// With clones the pose block is not faded (it would grow without bound): the report says so (λ_pose = 1) while the
// velocity and bias blocks carry the factor that was applied.
TEST(Filter, ReportsTheFadingFactorsApplied) {
  FilterOptions fo;
  fo.fading.mode = FadingOptions::Mode::Single;
  fo.robust.mode = RobustOptions::Mode::Off;
  ErrorStateFilter f(fo);
  f.initialize(NavState{}, initial_P(), level(0));
  Timestamp t = 0;
  bool faded = false;
  for (int e = 0; e < 12; ++e) {
    f.add_clone();
    for (int i = 0; i < 40; ++i) f.propagate(level(t += kStep));
    // A relative motion 5 cm off what the IMU says, told 1 mm: innovations far above S₀, so λ > 1.
    const Pose motion(Quat::Identity(), Vec3(0.05, 0, 0));
    const int c = static_cast<int>(f.clones().size()) - 1;
    const EpochReport r = f.update(relative_pose_measurement(f.state(), f.clones()[c], c, f.error_dim(), motion,
                                                             Mat6::Identity() * 1e-6));
    EXPECT_EQ(r.lambdas[0], 1.0) << "epoch " << e;
    EXPECT_EQ(r.lambdas[1], r.lambdas[2]);
    faded |= r.lambdas[1] > 1.0;
  }
  EXPECT_TRUE(faded);
}

TEST(Filter, CoastingReportsAndGrowsUncertainty) {
  ErrorStateFilter f(FilterOptions{});
  f.initialize(NavState{}, initial_P(), level(0));
  for (int k = 1; k <= 200; ++k) f.propagate(level(k * kStep));
  const EpochReport c = f.coast();
  EXPECT_EQ(c.outcome, EpochReport::Outcome::Coasting);
  EXPECT_EQ(c.dof, 0);
  EXPECT_GT(c.sigmas[kDp], 0.01);
  EXPECT_EQ(f.accumulated_phi(), Mat15::Identity());
}

TEST(Filter, OptionsValidation) {
  test::expect_options_validation<FilterOptions>(
      {{"q_scale", [](FilterOptions& o) { o.q_scale = 0; }},
       {"max_iterations", [](FilterOptions& o) { o.max_iterations = 0; }},
       {"reject_probability", [](FilterOptions& o) { o.robust.reject_probability = 0.5; }}});
  FilterOptions o;
  o.robust.reject_probability = 0.5;
  EXPECT_THROW(ErrorStateFilter{o}, std::invalid_argument);
}

}  // namespace
}  // namespace vinav

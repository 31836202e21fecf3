// Factors, the Ceres problem and marginalisation: Jacobians against numeric ones in the vinav error state, noise-free
// recovery of the truth by the batch and the window, the window's prior against the batch's marginal, degenerate
// problems reported.
#include "vinav/estimation/graph/factor_graph.h"

#include <gtest/gtest.h>

#include "graph_test_utils.h"
#include "test_utils.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/keyframe_plan.h"
#include "vinav/estimation/graph/sliding_window.h"
#include "vinav/sensors/gravity.h"

namespace vinav {
namespace {

using test::exact_fixes;
using test::factor_residual;
using test::kDeg;
using test::kGravity;
using test::make_world;
using test::perturbed;
using test::start_cov;
using test::test_options;
using test::World;

TEST(Factors, JacobiansInTheVinavErrorStateMatchNumericOnes) {
  const World w = make_world(1.0);
  std::vector<GraphKeyframe> kfs = {GraphKeyframe::from(w.truth[0]), GraphKeyframe::from(w.truth[100])};
  // Move away from the exact point so every residual and rotation log is non-zero.
  Eigen::VectorXd d0(30);
  for (int i = 0; i < 30; ++i) d0[i] = 0.01 * std::sin(1.0 + 3.7 * i);
  kfs = perturbed(kfs, d0);
  const ProcessNoise noise = test::test_noise();
  const auto pre = preintegrate(w.imu, w.truth[0].t, w.truth[100].t, SinsOptions{}, noise, w.truth[0].bg, w.truth[0].ba);
  Mat6 cov = Mat6::Identity() * 1e-4;
  cov(0, 4) = cov(4, 0) = 2e-5;
  const Pose T01 = w.truth[0].pose().inverse() * w.truth[100].pose();
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(9, 15);
  const std::vector<Factor> factors = {
      imu_factor(0, 1, pre, ImuJacobians::Analytic),
      imu_factor(0, 1, pre, ImuJacobians::Autodiff),
      bias_factor(0, 1, pre.dt(), noise),
      linear_prior_factor(1, w.truth[100], A, Eigen::VectorXd::Random(9)),
      gaussian_prior_factor(0, w.truth[0], start_cov()),
      absolute_pose_factor(1, w.truth[100].pose().boxplus(Vec6::Constant(0.01)), cov, 0.0),
      relative_pose_factor(0, 1, T01, cov, 0.0),
  };
  for (const Factor& f : factors) {
    const LinearizedFactor lin =
        linearize(f, {0, 1}, [&](std::int64_t id) -> const GraphKeyframe& { return kfs[id]; }, kGravity);
    using V = Eigen::VectorXd;
    const Eigen::MatrixXd numeric = test::numeric_jacobian<V>(
        [&](const V& d) { return factor_residual(f, perturbed(kfs, d)); },
        [](const V& x, const V& d) -> V { return x + d; }, V::Zero(30), 30, 1e-6);
    EXPECT_NEAR((lin.r - factor_residual(f, kfs)).norm(), 0.0, 1e-12);
    test::expect_jacobian_near("factor kind " + std::to_string(static_cast<int>(f.kind)), lin.J, numeric,
                               1e-5 * std::max(1.0, numeric.cwiseAbs().maxCoeff()));
  }
}

TEST(Factors, RejectCovariancesThatAreNotPositiveDefinite) {
  Mat6 bad = Mat6::Identity();
  bad(2, 2) = -1;
  EXPECT_THROW(absolute_pose_factor(0, Pose(), bad, 0.0), std::invalid_argument);
  Mat6 nan = Mat6::Identity();
  nan(1, 1) = NAN;
  EXPECT_THROW(relative_pose_factor(0, 1, Pose(), nan, 0.0), std::invalid_argument);
  EXPECT_THROW(bias_factor(0, 1, 0.0, test::test_noise()), std::invalid_argument);
}

TEST(BatchSmoother, NoiseFreeRecoversTheTruthFromAPerturbedStart) {
  const World w = make_world(6.0);
  const auto fixes = exact_fixes(w, 100);  // 2 Hz
  NavState x0 = w.truth[0];
  const NavState start = x0.boxplus((Vec15() << Vec3(0.01, -0.01, 0.005), Vec3(0.03, 0.02, -0.02),
                                     Vec3(0.005, -0.004, 0.006), Vec3(1e-3, -1e-3, 2e-3), Vec3(0.02, 0.01, -0.03))
                                        .finished());
  GraphOptions o = test_options();
  o.keyframe_period_s = 0.1;
  // A weak prior at the perturbed start: the exact fixes and IMU must pull every state back to the truth.
  const BatchOutput out = run_batch(w.imu, fixes, o, start, start_cov() * 100);
  ASSERT_TRUE(out.ok) << out.report.message;
  EXPECT_NE(out.report.linear_solver.find("SPARSE_NORMAL_CHOLESKY"), std::string::npos) << out.report.linear_solver;
  EXPECT_EQ(out.counts.absolute, static_cast<int>(fixes.size()));
  double worst_p = 0, worst_v = 0;
  for (const NavState& x : out.keyframes) {
    if (x.t == w.truth[0].t) continue;  // the start itself is pulled by the (wrong) prior too
    worst_p = std::max(worst_p, (x.p - w.at(x.t).p).norm());
    worst_v = std::max(worst_v, (x.v - w.at(x.t).v).norm());
  }
  // Not zero: the prior at the perturbed start is a (weak) wrong measurement; 5 cm·√100 prior vs exact fixes.
  EXPECT_LT(worst_p, 2e-3);
  EXPECT_LT(worst_v, 5e-3);
  // With the prior at the truth, the solution is the truth to solver precision.
  const BatchOutput exact = run_batch(w.imu, fixes, o, w.truth[0], start_cov());
  ASSERT_TRUE(exact.ok);
  for (const NavState& x : exact.keyframes) {
    EXPECT_LT((x.p - w.at(x.t).p).norm(), 1e-7);
    EXPECT_LT(rotation_angle(x.q, w.at(x.t).q), 1e-8);
    EXPECT_LT((x.bg - w.at(x.t).bg).norm(), 1e-8);
  }
  // The IMU-rate trajectory passes through the truth at every sample (blend of exact predictions).
  double worst_body = 0;
  for (const StampedPose& p : exact.body) worst_body = std::max(worst_body, (p.p - w.at(p.t).p).norm());
  EXPECT_LT(worst_body, 1e-7);
}

TEST(BatchSmoother, RepreintegrationAtTheSolvedBiasesRemovesTheFirstOrderBiasError) {
  const World w = make_world(4.0);
  const auto fixes = exact_fixes(w, 100);
  // Started 5 mrad/s and 0.05 m/s² off in the biases, under a weak prior: the first-order bias correction of the
  // preintegration leaves an error that re-preintegrating at the solved biases removes.
  NavState start = w.truth[0];
  start.bg += Vec3(5e-3, -5e-3, 2e-3);
  start.ba += Vec3(0.05, -0.03, 0.02);
  auto worst = [&](int passes) {
    GraphOptions o = test_options();
    o.repreintegration_passes = passes;
    const BatchOutput out = run_batch(w.imu, fixes, o, start, start_cov() * 1e4);
    EXPECT_TRUE(out.ok) << out.report.message;
    double e = 0;
    for (const NavState& x : out.keyframes)
      if (x.t != w.truth[0].t) e = std::max(e, (x.p - w.at(x.t).p).norm() + (x.ba - w.at(x.t).ba).norm());
    return e;
  };
  const double first_order = worst(0), repreintegrated = worst(2);
  EXPECT_LT(repreintegrated, 0.1 * first_order) << first_order;  // measured 1.5e-5 -> 8.3e-7
  EXPECT_LT(repreintegrated, 2e-6);
}

// Exact relative motions between the truth's states every `every` samples (camera = body), the first from x0.
std::vector<PoseMeasurement> exact_relative(const World& w, int every) {
  std::vector<PoseMeasurement> out;
  for (size_t k = every; k < w.truth.size(); k += every) {
    const Pose T = w.truth[k - every].pose().inverse() * w.truth[k].pose();
    PoseMeasurement m;
    m.t_ref = w.truth[k - every].t, m.t_cur = w.truth[k].t, m.q = T.q, m.p = T.p;
    m.cov = (Vec6() << Vec3::Constant(1e-4), Vec3::Constant(std::pow(0.5 * kDeg, 2))).finished().asDiagonal();
    out.push_back(m);
  }
  return out;
}

TEST(BatchSmoother, KeyframesStartFromTheGivenStates) {
  // Relative motions only: without start states the keyframes start from dead reckoning from x0, 0.2 m/s off in v
  // (2 m after 10 s); started from the truth's states (the first keyframe too), only the prior's term ½ (0.2 / σ_v)²
  // is left of the cost.
  const World w = test::moving_world(10.0);
  const auto relative = exact_relative(w, 200);  // 1 Hz
  NavState x0 = w.truth[0];
  x0.v += Vec3(0.2, 0, 0);
  GraphOptions o = test_options();
  o.repreintegration_passes = 0;  // the report is the one solve's
  const double sigma_v = std::sqrt(start_cov()(kDv, kDv));
  const BatchOutput from_truth = run_batch(w.imu, relative, o, x0, start_cov(), &w.truth);
  ASSERT_TRUE(from_truth.ok) << from_truth.report.message;
  EXPECT_NEAR(from_truth.report.initial_cost, 0.5 * std::pow(0.2 / sigma_v, 2), 1e-6);
  const BatchOutput dead_reckoned = run_batch(w.imu, relative, o, x0, start_cov());
  ASSERT_TRUE(dead_reckoned.ok) << dead_reckoned.report.message;
  EXPECT_GT(dead_reckoned.report.initial_cost, 100 * from_truth.report.initial_cost);
  // The same least-squares problem: the same solution from either start.
  ASSERT_EQ(from_truth.keyframes.size(), dead_reckoned.keyframes.size());
  for (size_t k = 0; k < from_truth.keyframes.size(); ++k) {
    EXPECT_LT((from_truth.keyframes[k].p - dead_reckoned.keyframes[k].p).norm(), 1e-6) << k;
    EXPECT_LT(rotation_angle(from_truth.keyframes[k].q, dead_reckoned.keyframes[k].q), 1e-6) << k;
  }
  // States away from every keyframe's stamp (more than 1 ms) are not taken.
  std::vector<NavState> shifted = w.truth;
  for (NavState& x : shifted) x.t += 2'000'000;
  EXPECT_NEAR(run_batch(w.imu, relative, o, x0, start_cov(), &shifted).report.initial_cost,
              dead_reckoned.report.initial_cost, 1e-6 * dead_reckoned.report.initial_cost);
}

TEST(KeyframePlan, WeightsScaleTheInformationAndZeroKeepsTheKeyframeOnly) {
  const World w = test::moving_world(5.0);
  const auto relative = exact_relative(w, 200);  // 1 Hz: 5 motions
  ASSERT_EQ(relative.size(), 5u);
  const GraphOptions o = test_options();
  const std::vector<double> weights = {1.0, 0.0, 0.5, 1.0, 1.0};
  const KeyframePlan plan = plan_keyframes(relative, w.truth[0].t, w.imu.back().t, o, &weights);
  // A rejected motion (weight 0) keeps its keyframe, so the next motion, from that frame, still has its reference.
  ASSERT_EQ(plan.keyframes.size(), 6u);
  EXPECT_EQ(plan.relative, 4);
  EXPECT_EQ(plan.weighted_out, 1);
  EXPECT_TRUE(plan.keyframes[2].measurements.empty());
  ASSERT_EQ(plan.keyframes[3].measurements.size(), 1u);
  const KeyframePlan plain = plan_keyframes(relative, w.truth[0].t, w.imu.back().t, o);
  EXPECT_EQ(plain.relative, 5);
  EXPECT_LT((plan.keyframes[3].measurements[0].cov - 2.0 * plain.keyframes[3].measurements[0].cov).norm(), 1e-15);
  EXPECT_LT((plan.keyframes[4].measurements[0].cov - plain.keyframes[4].measurements[0].cov).norm(), 1e-15);
  const std::vector<double> short_list = {1.0}, negative = {1.0, -1.0, 1.0, 1.0, 1.0};
  EXPECT_THROW(plan_keyframes(relative, w.truth[0].t, w.imu.back().t, o, &short_list), std::invalid_argument);
  EXPECT_THROW(plan_keyframes(relative, w.truth[0].t, w.imu.back().t, o, &negative), std::invalid_argument);
}

TEST(GraphOptions, TheRobustLossFollowsTheFilters) {
  FusionOptions f;
  EXPECT_EQ(graph_options_for(f).huber_probability, f.filter.robust.huber_probability);
  f.filter.robust.huber_probability = 0.95;
  EXPECT_EQ(graph_options_for(f).huber_probability, 0.95);
  f.filter.robust.mode = RobustOptions::Mode::Off;
  EXPECT_EQ(graph_options_for(f).huber_probability, 0.0);
  EXPECT_EQ(graph_options_for(f).huber_sigma(), 0.0);
}

TEST(SlidingWindow, NoiseFreeNewestAndLaggedStatesAreTheTruth) {
  const World w = make_world(8.0);
  const auto fixes = exact_fixes(w, 50);  // 4 Hz: 31 keyframes
  WindowOptions wo;
  wo.size = 5;
  const WindowOutput out = run_window(w.imu, fixes, test_options(), wo, w.truth[0], start_cov());
  ASSERT_TRUE(out.ok) << out.message;
  ASSERT_EQ(out.lag.size(), out.newest.size());
  for (size_t k = 0; k < out.lag.size(); ++k) {
    EXPECT_LT((out.newest[k].p - w.at(out.newest[k].t).p).norm(), 1e-7) << k;
    EXPECT_LT((out.lag[k].p - w.at(out.lag[k].t).p).norm(), 1e-7) << k;
    EXPECT_LT(rotation_angle(out.lag[k].q, w.at(out.lag[k].t).q), 1e-8) << k;
  }
}

// The stacked residual of a set of factors over keyframes 0..K−1, for a numeric Jacobian in the vinav error state
// that shares no code with linearize() or marginalize_oldest().
Eigen::VectorXd stacked(const std::vector<Factor>& fs, const std::vector<GraphKeyframe>& kfs) {
  std::vector<Eigen::VectorXd> parts;
  int n = 0;
  for (const Factor& f : fs) {
    parts.push_back(factor_residual(f, kfs));
    n += static_cast<int>(parts.back().size());
  }
  Eigen::VectorXd r(n);
  int at = 0;
  for (const auto& p : parts) {
    r.segment(at, p.size()) = p;
    at += static_cast<int>(p.size());
  }
  return r;
}

TEST(SlidingWindow, MarginalPriorEqualsTheBatchMarginal) {
  const World w = make_world(2.0);
  const auto fixes = exact_fixes(w, 40);  // keyframes every 0.2 s
  GraphOptions o = test_options();
  KeyframePlan plan = plan_keyframes(fixes, w.truth[0].t, w.imu.back().t, o);
  plan.keyframes.resize(4);
  // Keyframes away from the truth, so the gradient part of the prior is exercised too.
  FactorGraph graph;
  add_start_keyframe(graph, plan, w.imu, w.truth[0], start_cov(), o);
  for (size_t k = 1; k < 4; ++k) add_planned_keyframe(graph, plan, k, w.imu, o);
  std::vector<GraphKeyframe> kfs;
  for (std::int64_t id = 0; id < 4; ++id) {
    Vec15 d;
    for (int i = 0; i < 15; ++i) d[i] = 0.003 * std::cos(0.7 * i + id);
    graph.keyframe(id) = GraphKeyframe::from(graph.keyframe(id).state().boxplus(d));
    kfs.push_back(graph.keyframe(id));
  }
  // The batch: every factor reading keyframes 0 or 1 (what the window folds into its prior on keyframe 2).
  std::vector<Factor> folded;
  for (const Factor& f : graph.factors())
    if (f.first_keyframe() <= 1) folded.push_back(f);
  using V = Eigen::VectorXd;
  const V r = stacked(folded, kfs);
  const Eigen::MatrixXd J = test::numeric_jacobian<V>([&](const V& d) { return stacked(folded, perturbed(kfs, d)); },
                                                      [](const V& x, const V& d) -> V { return x + d; }, V::Zero(60),
                                                      60, 1e-6);
  // Batch marginal of keyframe 2 over [0, 1, 2] (keyframe 3 is not read by these factors): information and gradient.
  const Eigen::MatrixXd H = (J.transpose() * J).topLeftCorner(45, 45);
  const V g = (J.transpose() * r).head(45);
  const Eigen::MatrixXd Hmm_inv = H.topLeftCorner(30, 30).inverse();
  const Eigen::MatrixXd H_marg = H.bottomRightCorner(15, 15) - H.block(30, 0, 15, 30) * Hmm_inv * H.block(0, 30, 30, 15);
  const V g_marg = g.tail(15) - H.block(30, 0, 15, 30) * Hmm_inv * g.head(30);

  graph.marginalize_oldest();
  graph.marginalize_oldest();
  ASSERT_EQ(graph.first_id(), 2);
  ASSERT_EQ(graph.count(Factor::Kind::Prior), 1);
  const Factor* prior = nullptr;
  for (const Factor& f : graph.factors())
    if (f.kind == Factor::Kind::Prior) prior = &f;
  const LinearizedFactor lin =
      linearize(*prior, {2}, [&](std::int64_t id) -> const GraphKeyframe& { return graph.keyframe(id); });
  const Eigen::MatrixXd H_window = lin.J.transpose() * lin.J;
  const V g_window = lin.J.transpose() * lin.r;
  const double scale = H_marg.cwiseAbs().maxCoeff();
  EXPECT_LT((H_window - H_marg).cwiseAbs().maxCoeff() / scale, 1e-6)
      << "window\n" << H_window << "\nbatch\n" << H_marg;
  EXPECT_LT((g_window - g_marg).cwiseAbs().maxCoeff() / g_marg.cwiseAbs().maxCoeff(), 1e-6);
}

TEST(SchurMarginalPrior, DropsDirectionsBelowTheFloor) {
  // Variable 0 is marginalised; variable 2 is informed by nothing: its direction must stay uninformed.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, 3);
  H << 4, 1, 0, 1, 3, 0, 0, 0, 1e-14;
  const Eigen::VectorXd g = Eigen::Vector3d(1, 2, 0);
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  schur_marginal_prior(H, g, 1, 1e-10, &A, &b);
  ASSERT_EQ(A.rows(), 1);
  EXPECT_NEAR((A.transpose() * A)(0, 0), 3 - 1.0 / 4, 1e-12);
  EXPECT_NEAR((A.transpose() * b)(0), 2 - 1.0 / 4, 1e-12);
  EXPECT_NEAR(A(0, 1), 0.0, 1e-12);
}

TEST(BatchSmoother, DegenerateProblemsAreReportedNotSolved) {
  const World w = make_world(3.0);
  const GraphOptions o = test_options();
  const BatchOutput none = run_batch(w.imu, {}, o, w.truth[0], start_cov());
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.report.message.find("degenerate"), std::string::npos) << none.report.message;
  const auto one = exact_fixes(w, 300);
  ASSERT_EQ(one.size(), 2u);
  const BatchOutput few = run_batch(w.imu, {one[0]}, o, w.truth[0], start_cov());
  EXPECT_FALSE(few.ok);
  EXPECT_NE(few.report.message.find("1 absolute"), std::string::npos) << few.report.message;
  FactorGraph free_gauge;
  free_gauge.add_keyframe(w.truth[0]);
  const GraphSolveReport r = free_gauge.solve(GraphSolverOptions{});
  EXPECT_FALSE(r.usable);
  EXPECT_NE(r.message.find("gauge"), std::string::npos);
  // Failed VO frames are counted, not used.
  auto failed = exact_fixes(w, 100);
  failed[0].status = PoseMeasurement::Status::TooFewInliers;
  const BatchOutput skipped = run_batch(w.imu, failed, o, w.truth[0], start_cov());
  EXPECT_EQ(skipped.counts.skipped_status, 1);
}

TEST(GraphOptions, ValidationNamesTheKey) {
  GraphOptions ok;
  std::string why;
  EXPECT_TRUE(ok.IsValid(&why)) << why;
  test::expect_options_validation<GraphOptions>({
      {"earth_rate", [](GraphOptions& o) { o.sins.earth_rate = true; }},
      {"tau", [](GraphOptions& o) { o.sins.gyro_bias_tau_s = 10; }},
      {"keyframe_period_s", [](GraphOptions& o) { o.keyframe_period_s = 0.001; }},
      {"huber_probability", [](GraphOptions& o) { o.huber_probability = 1.5; }},
      {"gyro_noise_scale", [](GraphOptions& o) { o.gyro_noise_scale = 0; }},
      {"repreintegration_passes", [](GraphOptions& o) { o.repreintegration_passes = -1; }},
  });
  EXPECT_FALSE(sparse_backend().empty());
}

// A member's reason comes under the member's key (FieldCheck), as in a pipeline file's sections.
TEST(GraphOptions, AMembersReasonComesUnderItsName) {
  GraphOptions o;
  o.solver.max_iterations = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "solver.max_iterations: expected an integer >= 1, got 0");
  o = GraphOptions{};
  o.imu.accel_random_walk = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "imu.accel_random_walk: expected a number > 0 (the bias factors), got 0");
  WindowOptions w;
  w.marginalization.eigen_floor = 1;
  EXPECT_FALSE(w.IsValid(&why));
  EXPECT_EQ(why, "marginalization.eigen_floor: expected a number in (0, 1), got 1");
}

}  // namespace
}  // namespace vinav

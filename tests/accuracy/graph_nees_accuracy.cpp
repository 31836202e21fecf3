// Monte-Carlo consistency of the full batch (issue 17 Tests: "with noise, batch NEES over ≥ 20 seeds inside its
// bounds"): 25 seeds of the simulated polygon (IMU synthesised along the robot path, Xsens MTi densities with
// random-walk biases, the same model in the graph), 1 Hz pose fixes from the truth with white noise of known
// covariance (1 cm, 0.5° per axis), the start drawn from the prior N(truth, P0). The batch's covariance is the inverse
// of its Gauss-Newton information at the solution, every factor linearised in the vinav error state (linearize()).
// Three studies: the Xsens initial bias σ with the first-order bias correction of the preintegration only, the same
// with one re-preintegration pass, and 10× smaller initial bias errors. Prints the 25-run average NEES per keyframe
// against its χ² band (15-D state, 6-D pose, 3-D blocks) and asserts the claims it prints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "vinav/estimation/coupling.h"
#include "vinav/estimation/fusion.h"
#include "nees_sums.h"
#include "sim_polygon_run.h"
#include "vinav/estimation/graph/batch_smoother.h"

namespace vinav {
namespace {

constexpr double kDegree = M_PI / 180.0;
constexpr int kRuns = 25;
constexpr double kSigmaM = 0.01, kSigmaRad = 0.5 * kDegree;

void add_run(std::uint64_t seed, bool small_bias_error, int passes, test::NeesSums* acc) {
  ImuNoiseParams noise = sim::xsens_mti_noise();
  noise.gyro_bias_tau = noise.accel_bias_tau = 0;  // random-walk biases (as when these figures were measured)
  if (small_bias_error) noise.gyro_bias_init_sigma = 0.001, noise.accel_bias_init_sigma = 0.01;
  const test::SimPolygonRun run(seed, noise);
  const std::vector<ImuSample>& imu = run.imu;
  auto truth_at = [&](size_t k) { return run.truth(k); };
  std::mt19937_64 rng(seed * 6151 + 29);
  std::normal_distribution<double> n01;
  const size_t step = static_cast<size_t>(std::llround(run.synth.rate_hz));  // 1 Hz fixes at IMU samples
  std::vector<StampedPose> poses;
  std::vector<size_t> at = {0};
  for (size_t k = step; k < imu.size(); k += step) {
    const Pose T = truth_at(k).pose().boxplus((Vec6() << kSigmaM * n01(rng), kSigmaM * n01(rng), kSigmaM * n01(rng),
                                                kSigmaRad * n01(rng), kSigmaRad * n01(rng), kSigmaRad * n01(rng))
                                                   .finished());
    poses.push_back({imu[k].t, T.q, T.p});
    at.push_back(k);
  }
  GraphOptions o;
  o.imu = noise;
  o.coupling.world_is_filter_world = true;
  o.huber_probability = 0;  // Gaussian noise: the plain least-squares problem whose covariance is checked
  o.repreintegration_passes = passes;
  const Mat15 P0 = initial_covariance(0.01, 0.02, 1.0 * kDegree, noise);
  Vec15 e0;
  const Eigen::LLT<Mat15> L0(P0);
  for (int i = 0; i < 15; ++i) e0[i] = n01(rng);
  const NavState x0 = truth_at(0).boxplus(L0.matrixL() * e0);  // drawn from the prior
  const KeyframePlan plan = plan_keyframes(pose_fixes(poses, kSigmaM, kSigmaRad), x0.t, imu.back().t, o);
  ASSERT_EQ(plan.keyframes.size(), at.size());
  FactorGraph graph;
  const GraphSolveReport report = solve_batch_graph(graph, plan, imu, o, x0, P0);
  ASSERT_TRUE(report.usable) << report.message;

  // Information of the whole problem at the solution, in the vinav error state of every keyframe.
  const int n = static_cast<int>(graph.size());
  std::vector<std::int64_t> ids;
  for (std::int64_t id = graph.first_id(); id <= graph.last_id(); ++id) ids.push_back(id);
  const Vec3 g = graph.gravity();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kErrorDim * n, kErrorDim * n);
  for (const Factor& f : graph.factors()) {
    const LinearizedFactor lin =
        linearize(f, ids, [&](std::int64_t id) -> const GraphKeyframe& { return graph.keyframe(id); }, g.data());
    H += lin.J.transpose() * lin.J;
  }
  const Eigen::MatrixXd P = H.ldlt().solve(Eigen::MatrixXd::Identity(kErrorDim * n, kErrorDim * n));
  acc->start(n);
  for (int k = 0; k < n && k < static_cast<int>(acc->full.size()); ++k)
    acc->add(k, graph.keyframe(ids[k]).state().boxminus(truth_at(at[k])),
             P.block<kErrorDim, kErrorDim>(kErrorDim * k, kErrorDim * k));
}

struct Summary {
  double frac_full, mean_full, frac_pose, mean_pose, ba;
};

Summary run_study(const char* name, bool small_bias_error, int passes) {
  test::NeesSums acc;
  for (int r = 0; r < kRuns; ++r) add_run(1 + r, small_bias_error, passes, &acc);
  EXPECT_FALSE(acc.full.empty());
  const test::NeesBandSummary full = test::summarise_nees(acc.full, kRuns, 15),
                              pose = test::summarise_nees(acc.pose, kRuns, 6);
  std::printf("%s (%d runs, %zu keyframes): average NEES 15-D %.2f (band [%.2f, %.2f]; %.0f %% of keyframes inside), "
              "6-D pose %.2f ([%.2f, %.2f]; %.0f %%); 3-D blocks ",
              name, kRuns, acc.full.size(), full.mean, full.band.lo, full.band.hi, 100 * full.inside, pose.mean,
              pose.band.lo, pose.band.hi, 100 * pose.inside);
  test::print_block_nees(acc);
  std::printf("\n");
  return {full.inside, full.mean, pose.inside, pose.mean, acc.block_mean(4)};
}

TEST(GraphNees, BatchIsConsistentOverMonteCarloRuns) {
  const Summary xsens = run_study("Xsens initial bias σ (0.01 rad/s, 0.1 m/s²), first-order bias correction", false, 0);
  const Summary re = run_study("Xsens initial bias σ, one re-preintegration pass", false, 1);
  const Summary small = run_study("initial bias σ 0.001 rad/s, 0.01 m/s², first-order bias correction", true, 0);
  std::printf("CLAIM batch NEES: the pose is consistent in every case (6-D mean %.2f / %.2f / %.2f); the 15-D state only "
              "when the start's biases are close or the IMU factors are re-preintegrated (15-D mean %.2f first-order "
              "from the Xsens σ, b_a %.2f; %.2f re-preintegrated; %.2f from small bias errors)\n",
              xsens.mean_pose, re.mean_pose, small.mean_pose, xsens.mean_full, xsens.ba, re.mean_full,
              small.mean_full);
  for (const Summary* s : {&xsens, &re, &small}) {
    EXPECT_GT(s->frac_pose, 0.9);
    EXPECT_NEAR(s->mean_pose, 6.0, 0.6);
  }
  EXPECT_GT(xsens.ba, 30.0);  // measured 100.7: over-confident
  for (const Summary* s : {&re, &small}) {  // measured 16.41 and 16.47, 85 % inside
    EXPECT_NEAR(s->mean_full, 15.0, 2.0);
    EXPECT_GT(s->frac_full, 0.75);
    EXPECT_LT(s->ba, 4.5);
  }
}

}  // namespace
}  // namespace vinav

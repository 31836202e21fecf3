// Per-keyframe marginal covariances of the batch: the chain recursion against the dense inverse of the whole
// Gauss-Newton information, through run_batch, and the graphs it refuses.
#include "vinav/estimation/graph/keyframe_covariance.h"

#include <gtest/gtest.h>

#include "graph_test_utils.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/keyframe_plan.h"

namespace vinav {
namespace {

using test::exact_fixes;
using test::make_world;
using test::start_cov;
using test::test_options;
using test::World;

// The dense inverse of the information of every factor, in the vinav error state (what the recursion must equal).
Eigen::MatrixXd dense_covariance(const FactorGraph& graph) {
  std::vector<std::int64_t> ids;
  for (std::int64_t id = graph.first_id(); id <= graph.last_id(); ++id) ids.push_back(id);
  const int n = static_cast<int>(ids.size()) * kErrorDim;
  const Vec3 g = graph.gravity();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (const Factor& f : graph.factors()) {
    const LinearizedFactor lin =
        linearize(f, ids, [&](std::int64_t id) -> const GraphKeyframe& { return graph.keyframe(id); }, g.data());
    H += lin.J.transpose() * lin.J;
  }
  return H.ldlt().solve(Eigen::MatrixXd::Identity(n, n));
}

TEST(KeyframeCovariance, ChainRecursionEqualsTheDenseInverse) {
  const World w = make_world(3.0);
  GraphOptions o = test_options();
  o.keyframe_period_s = 0.1;
  o.huber_probability = 0.99;  // the robust loss enters both by its IRLS weight
  const auto fixes = exact_fixes(w, 100);
  const KeyframePlan plan = plan_keyframes(fixes, w.truth[0].t, w.imu.back().t, o);
  FactorGraph graph;
  ASSERT_TRUE(solve_batch_graph(graph, plan, w.imu, o, w.truth[0], start_cov()).usable);
  ASSERT_GT(graph.size(), 20u);
  const KeyframeCovariances c = keyframe_marginal_covariances(graph);
  ASSERT_TRUE(c.ok) << c.message;
  ASSERT_EQ(c.P.size(), graph.size());
  const Eigen::MatrixXd P = dense_covariance(graph);
  for (size_t k = 0; k < c.P.size(); ++k) {
    const Mat15 Pk = P.block<kErrorDim, kErrorDim>(kErrorDim * k, kErrorDim * k);
    EXPECT_LT((c.P[k] - Pk).cwiseAbs().maxCoeff(), 1e-9 * Pk.cwiseAbs().maxCoeff()) << "keyframe " << k;
  }
  // The start is informed by the prior and the data after it: tighter than the prior alone.
  EXPECT_LT(c.P[0](0, 0), start_cov()(0, 0));

  // run_batch hands the same matrices out when asked, and none otherwise.
  o.keyframe_covariances = true;
  const BatchOutput b = run_batch(w.imu, fixes, o, w.truth[0], start_cov());
  ASSERT_TRUE(b.ok);
  ASSERT_EQ(b.covariances.size(), b.keyframes.size()) << b.covariance_message;
  EXPECT_LT((b.covariances.back() - c.P.back()).cwiseAbs().maxCoeff(), 1e-9 * c.P.back().cwiseAbs().maxCoeff());
  o.keyframe_covariances = false;
  EXPECT_TRUE(run_batch(w.imu, fixes, o, w.truth[0], start_cov()).covariances.empty());
}

TEST(KeyframeCovariance, RefusesGraphsThatAreNotAKeyframeChain) {
  const World w = make_world(2.0);
  GraphOptions o = test_options();
  o.estimate_td = true;
  o.keyframe_covariances = true;
  const BatchOutput b = run_batch(w.imu, exact_fixes(w, 100), o, w.truth[0], start_cov());
  ASSERT_TRUE(b.ok) << b.report.message;
  EXPECT_TRUE(b.covariances.empty());
  EXPECT_NE(b.covariance_message.find("td"), std::string::npos) << b.covariance_message;
  EXPECT_FALSE(keyframe_marginal_covariances(FactorGraph()).ok);
}

}  // namespace
}  // namespace vinav

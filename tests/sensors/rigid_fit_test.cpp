// The one rigid/similarity fit of the kernel: exact recovery, Eigen::umeyama agreement, weights, degenerate input.
#include "vinav/sensors/rigid_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace vinav {
namespace {

using Vec3 = Eigen::Vector3d;

struct Problem {
  std::vector<Vec3> src, dst;
  SimilarityTransform truth;
};

Problem random_problem(std::mt19937& rng, int n, bool with_scale, double noise) {
  std::normal_distribution<double> g(0.0, 1.0);
  Problem p;
  p.truth.R = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  p.truth.t = Vec3(g(rng), g(rng), g(rng)) * 3.0;
  p.truth.scale = with_scale ? std::exp(0.5 * g(rng)) : 1.0;
  for (int i = 0; i < n; ++i) {
    const Vec3 x(g(rng), g(rng), g(rng));
    p.src.push_back(x);
    p.dst.push_back(p.truth.apply(x) + noise * Vec3(g(rng), g(rng), g(rng)));
  }
  return p;
}

TEST(RigidFit, RecoversExactTransformsAndAgreesWithEigenUmeyama) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    const bool with_scale = trial % 2 == 1;
    const Problem p = random_problem(rng, 3 + trial % 20, with_scale, trial < 50 ? 0.0 : 0.05);
    const RigidFitResult r = fit_similarity(p.src, p.dst, with_scale);
    ASSERT_TRUE(r.ok) << r.reason;
    EXPECT_NEAR(r.transform.R.determinant(), 1.0, 1e-12);
    if (trial < 50) {
      EXPECT_TRUE(r.transform.R.isApprox(p.truth.R, 1e-9)) << trial;
      EXPECT_TRUE(r.transform.t.isApprox(p.truth.t, 1e-9)) << trial;
      EXPECT_NEAR(r.transform.scale, p.truth.scale, 1e-9);
    }
    // Eigen's own Umeyama (unweighted) on the same points: the same least-squares solution, noise or not.
    Eigen::Matrix3Xd a(3, p.src.size()), b(3, p.dst.size());
    for (size_t i = 0; i < p.src.size(); ++i) a.col(i) = p.src[i], b.col(i) = p.dst[i];
    const Eigen::Matrix4d T = Eigen::umeyama(a, b, with_scale);
    EXPECT_LT((T.topLeftCorner<3, 3>() - r.transform.scale * r.transform.R).norm(), 1e-9) << trial;
    EXPECT_LT((T.topRightCorner<3, 1>() - r.transform.t).norm(), 1e-9) << trial;
  }
}

TEST(RigidFit, WeightsSelectThePointsThatCount) {
  std::mt19937 rng(3);
  Problem p = random_problem(rng, 30, false, 0.0);
  std::vector<double> w(30, 1.0);
  for (int i = 0; i < 5; ++i) p.dst[i] += Vec3(10, -4, 7), w[i] = 0.0;  // gross outliers, weight 0
  const RigidFitResult r = fit_similarity(p.src, p.dst, false, w);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.transform.R.isApprox(p.truth.R, 1e-9));
  EXPECT_FALSE(fit_similarity(p.src, p.dst, false).transform.R.isApprox(p.truth.R, 1e-3));
}

TEST(RigidFit, RejectsWhatCannotBeFitWithAReason) {
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2), Vec3(3, 3, 3)};
  RigidFitResult r = fit_similarity(line, line, false);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("collinear"), std::string::npos) << r.reason;
  r = fit_similarity({Vec3(0, 0, 0), Vec3(1, 0, 0)}, {Vec3(0, 0, 0), Vec3(1, 0, 0)}, false);
  EXPECT_NE(r.reason.find("too few points (2, need 3)"), std::string::npos) << r.reason;
  std::vector<Vec3> bad = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, std::nan(""), 0)};
  EXPECT_NE(fit_similarity(bad, bad, false).reason.find("non-finite"), std::string::npos);
  EXPECT_NE(fit_similarity(line, line, false, {1, 1, -1, 1}).reason.find("weights"), std::string::npos);
  EXPECT_NE(fit_similarity(line, line, false, {0, 0, 0, 0}).reason.find("all weights are zero"), std::string::npos);
  EXPECT_NE(check_point_pairs(line, bad, {}, 3).find("differ in size"), std::string::npos);
}

TEST(RigidFit, NearestRotationProjectsOntoSO3) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix3d noisy = R;
  noisy(0, 1) += 1e-5;
  noisy(2, 0) -= 2e-5;
  const Eigen::Matrix3d P = nearest_rotation(noisy);
  EXPECT_NEAR(P.determinant(), 1.0, 1e-12);
  EXPECT_LT((P.transpose() * P - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((P - R).norm(), 3e-5);
  EXPECT_LT((nearest_rotation(R) - R).norm(), 1e-12);
  // A reflection is mapped to a proper rotation, not to itself.
  EXPECT_NEAR(nearest_rotation(-Eigen::Matrix3d::Identity()).determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace vinav

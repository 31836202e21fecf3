// Adaptive fading factor: V recursion, whitened trace ratio, clamping, weights, per-group factors.
#include "vinav/estimation/fading.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "test_utils.h"

namespace vinav {
namespace {

Eigen::VectorXd draw(std::mt19937& rng, const Eigen::MatrixXd& cov) {
  std::normal_distribution<double> n01;
  Eigen::VectorXd z(cov.rows());
  for (int i = 0; i < z.size(); ++i) z[i] = n01(rng);
  return Eigen::LLT<Eigen::MatrixXd>(cov).matrixL() * z;
}

TEST(Fading, OptionsValidation) {
  test::expect_options_validation<FadingOptions>({{"rho", [](FadingOptions& o) { o.rho = 1.0; }},
                                                  {"lambda_max", [](FadingOptions& o) { o.lambda_max = 0.5; }},
                                                  {"beta", [](FadingOptions& o) { o.beta = -1; }}});
  FadingOptions::Mode m;
  EXPECT_TRUE(parse_fading_mode("group", &m));
  EXPECT_EQ(m, FadingOptions::Mode::PerGroup);
  EXPECT_FALSE(parse_fading_mode("sometimes", &m));
}

TEST(Fading, OffReturnsOneAndTracksV) {
  FadingEstimator f;  // mode Off
  Eigen::MatrixXd S0 = Eigen::MatrixXd::Identity(2, 2) * 2.0;
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(2, 2);
  Eigen::VectorXd nu(2);
  nu << 3.0, -1.0;
  EXPECT_EQ(f.update(nu, S0, Z, Z, S0), 1.0);
  // Seeded with S0, then one step of V <- rho V + (1 - rho) nu nu^T.
  const Eigen::MatrixXd expected = 0.95 * S0 + 0.05 * nu * nu.transpose();
  EXPECT_LT((f.innovation_covariance() - expected).norm(), 1e-12);
  EXPECT_EQ(f.update(10 * nu, S0, Z, Z, S0), 1.0);
  EXPECT_LT((f.innovation_covariance() - (0.95 * expected + 0.05 * 100 * nu * nu.transpose())).norm(), 1e-9);
}

TEST(Fading, RecoversTheInflationOfThePredictedCovariance) {
  // S0 = M + R (no process noise), true innovation covariance 3 M + R: λ must converge to about 3.
  std::mt19937 rng(7);
  Eigen::MatrixXd M(3, 3), R = Eigen::MatrixXd::Identity(3, 3) * 0.5, Q = Eigen::MatrixXd::Zero(3, 3);
  M << 2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5;
  FadingOptions o;
  o.mode = FadingOptions::Mode::Single;
  o.rho = 0.99;
  FadingEstimator f(o);
  const Eigen::MatrixXd S0 = M + R, S_true = 3.0 * M + R;
  double mean = 0;
  int count = 0;
  for (int k = 0; k < 3000; ++k) {
    const double lambda = f.update(draw(rng, S_true), S0, Q, R, M);
    if (k >= 500) mean += lambda, ++count;
  }
  EXPECT_NEAR(mean / count, 3.0, 0.3);
}

TEST(Fading, ConsistentInnovationsGiveLambdaNearOne) {
  std::mt19937 rng(11);
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(6, 6), R = 0.2 * Eigen::MatrixXd::Identity(6, 6);
  Eigen::MatrixXd Q = 0.1 * Eigen::MatrixXd::Identity(6, 6);
  FadingOptions o;
  o.mode = FadingOptions::Mode::Single;
  FadingEstimator f(o);
  const Eigen::MatrixXd S0 = M + Q + R;
  double mean = 0;
  for (int k = 0; k < 2000; ++k) mean += f.update(draw(rng, S0), S0, Q, R, M) / 2000.0;
  EXPECT_LT(mean, 1.25);  // clamped at 1 from below, so a little above 1 on average
}

TEST(Fading, ClampsAtLambdaMax) {
  FadingOptions o;
  o.mode = FadingOptions::Mode::Single;
  o.lambda_max = 4.0;
  FadingEstimator f(o);
  Eigen::MatrixXd I = Eigen::MatrixXd::Identity(2, 2), Z = Eigen::MatrixXd::Zero(2, 2);
  Eigen::VectorXd nu(2);
  nu << 100.0, 100.0;
  EXPECT_EQ(f.update(nu, I, Z, Z, I), 4.0);
  // Whitening: the same physical situation in other units gives the same λ.
  Eigen::MatrixXd D = Eigen::Vector2d(1e-3, 1e2).asDiagonal();
  Eigen::VectorXd small(2);
  small << 1.5, 0.5;
  FadingEstimator a(o), b(o);
  Eigen::MatrixXd M = 0.7 * I, R = 0.3 * I;
  const double la = a.update(small, I, Z, R, M);
  const double lb = b.update(D * small, D * I * D, Z, D * R * D, D * M * D);
  EXPECT_NEAR(la, lb, 1e-9);
}

TEST(Fading, WeightedEpochMovesVLess) {
  Eigen::MatrixXd I = Eigen::MatrixXd::Identity(1, 1), Z = Eigen::MatrixXd::Zero(1, 1);
  Eigen::VectorXd nu(1);
  nu << 10.0;
  FadingEstimator full, weighted;
  full.update(nu, I, Z, Z, I, 1.0);
  weighted.update(nu, I, Z, Z, I, 0.2);
  const double vf = full.innovation_covariance()(0, 0), vw = weighted.innovation_covariance()(0, 0);
  EXPECT_NEAR(vf, 0.95 + 0.05 * 100, 1e-12);
  EXPECT_NEAR(vw, (1 - 0.01) + 0.01 * 100, 1e-12);
  EXPECT_LT(vw, vf);
  EXPECT_THROW(full.update(nu, I, Z, Z, I, 0.0), std::invalid_argument);
}

TEST(Fading, StrongTrackingMemoryFormula) {
  FadingOptions o;
  o.strong_tracking_memory = true;
  FadingEstimator f(o);
  Eigen::MatrixXd S0 = 2 * Eigen::MatrixXd::Identity(1, 1), Z = Eigen::MatrixXd::Zero(1, 1);
  Eigen::VectorXd nu(1);
  nu << 3.0;
  f.update(nu, S0, Z, Z, S0);
  EXPECT_NEAR(f.innovation_covariance()(0, 0), (0.95 * 2 + 9) / 1.95, 1e-12);
}

TEST(Fading, ReseedsWhenDimensionChanges) {
  FadingEstimator f;
  f.update(Eigen::VectorXd::Ones(6), Eigen::MatrixXd::Identity(6, 6), Eigen::MatrixXd::Zero(6, 6),
           Eigen::MatrixXd::Zero(6, 6), Eigen::MatrixXd::Identity(6, 6));
  f.update(Eigen::VectorXd::Zero(3), Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Zero(3, 3),
           Eigen::MatrixXd::Zero(3, 3), Eigen::MatrixXd::Identity(3, 3));
  EXPECT_EQ(f.innovation_covariance().rows(), 3);
  EXPECT_NEAR(f.innovation_covariance()(0, 0), 0.95, 1e-12);
}

TEST(Fading, PerGroupFindsTheInflatedBlock) {
  // Two 2-state groups, group 0 drives innovation components 0-1, group 1 drives 2-3 (H Φ = I).
  std::mt19937 rng(3);
  const int n = 4;
  Eigen::MatrixXd HPhi = Eigen::MatrixXd::Identity(n, n), P = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd R = 0.25 * Eigen::MatrixXd::Identity(n, n), Q = Eigen::MatrixXd::Zero(n, n);
  const std::vector<FadingGroup> groups{{{0, 1}}, {{2, 3}}};
  Eigen::MatrixXd S_true = HPhi * P * HPhi.transpose() + R;
  S_true.block(0, 0, 2, 2) *= 1.0;
  S_true.block(2, 2, 2, 2) = 4.0 * P.block(2, 2, 2, 2) + R.block(2, 2, 2, 2);
  FadingOptions o;
  o.mode = FadingOptions::Mode::PerGroup;
  o.rho = 0.99;
  FadingEstimator f(o);
  const Eigen::MatrixXd S0 = HPhi * P * HPhi.transpose() + R;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  int count = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::VectorXd l = f.update_groups(draw(rng, S_true), S0, Q, R, HPhi, P, groups);
    ASSERT_EQ(l.size(), 2);
    if (k >= 500) mean += l, ++count;
  }
  mean /= count;
  EXPECT_LT(mean[0], 1.3);
  EXPECT_NEAR(mean[1], 4.0, 0.4);
  // Single mode on the same data gives one shared factor between the two.
  o.mode = FadingOptions::Mode::Single;
  FadingEstimator s(o);
  Eigen::VectorXd l;
  for (int k = 0; k < 2000; ++k) l = s.update_groups(draw(rng, S_true), S0, Q, R, HPhi, P, groups);
  EXPECT_EQ(l[0], l[1]);
  EXPECT_GT(l[0], 1.5);
  EXPECT_LT(l[0], 3.5);
}

TEST(Fading, ApplyGroupFadingScalesCrossTermsBySqrt) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Ones(3, 3);
  apply_group_fading(A, {{{0}}, {{1}}}, Eigen::Vector2d(4.0, 9.0));
  EXPECT_NEAR(A(0, 0), 4.0, 1e-12);
  EXPECT_NEAR(A(1, 1), 9.0, 1e-12);
  EXPECT_NEAR(A(0, 1), 6.0, 1e-12);
  EXPECT_NEAR(A(2, 2), 1.0, 1e-12);  // outside every group
  EXPECT_NEAR(A(0, 2), 2.0, 1e-12);
}

}  // namespace
}  // namespace vinav

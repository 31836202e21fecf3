// RANSAC over 3-point samples: outliers, adaptive iterations, degenerate input, covariance.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <random>

#include "vinav/frontend/pose_covariance.h"
#include "vinav/frontend/ransac.h"

namespace vinav {
namespace {

struct Scene {
  std::vector<Vec3> x_ref, x_cur;
  std::vector<double> sigma;
  std::vector<char> is_inlier;
  Pose T_ref_cur;
};

/// Kinect-like points 0.8-3.5 m in front of the camera, noise σ = 1.425e-3 z², a fraction of gross outliers.
Scene make_scene(std::uint64_t seed, int n, double outlier_fraction, bool noise = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), z(0.8, 3.5), c(0, 1);
  std::normal_distribution<double> g(0, 1);
  Scene s;
  s.T_ref_cur = Pose(so3_exp(Vec3(0.05, -0.1, 0.08)), Vec3(0.12, -0.05, 0.2));
  for (int i = 0; i < n; ++i) {
    const double zc = z(rng);
    const Vec3 xc(u(rng) * zc * 0.6, u(rng) * zc * 0.45, zc);
    const double sig = 1.425e-3 * zc * zc;
    Vec3 xr = s.T_ref_cur * xc;
    const bool outlier = c(rng) < outlier_fraction;
    if (outlier) xr += Vec3(u(rng), u(rng), u(rng)) * 0.5;
    else if (noise) xr += sig * Vec3(g(rng), g(rng), g(rng)) / std::sqrt(2.0);
    s.x_cur.push_back(noise && !outlier ? xc + sig * Vec3(g(rng), g(rng), g(rng)) / std::sqrt(2.0) : xc);
    s.x_ref.push_back(xr);
    s.sigma.push_back(sig);
    s.is_inlier.push_back(!outlier);
  }
  return s;
}

TEST(Ransac, RecoversTheMotionWithHalfTheMatchesOutliers) {
  const Scene s = make_scene(11, 300, 0.5);
  const RansacResult r = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma);
  ASSERT_TRUE(r.measurement.ok()) << r.measurement.reason;
  EXPECT_LT((r.T_ref_cur.p - s.T_ref_cur.p).norm(), 0.003);
  EXPECT_LT(rotation_angle(r.T_ref_cur.q, s.T_ref_cur.q), 0.002);
  int wrong = 0, true_inliers = 0;
  for (size_t i = 0; i < s.is_inlier.size(); ++i) {
    true_inliers += s.is_inlier[i];
    if (r.inlier[i] && !s.is_inlier[i]) ++wrong;
  }
  EXPECT_LE(wrong, 3);  // an outlier may land within a few σ of the truth by chance
  EXPECT_GT(r.measurement.inliers, 0.9 * true_inliers);
  EXPECT_EQ(r.measurement.matches, 300);
  EXPECT_TRUE(r.measurement.cov.allFinite());
  // The reported covariance is positive definite and roughly consistent with the error actually made.
  Eigen::SelfAdjointEigenSolver<Mat6> es(r.measurement.cov);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  const Vec6 err = s.T_ref_cur.boxminus(r.T_ref_cur);
  EXPECT_LT(err.dot(r.measurement.cov.inverse() * err), 40.0);  // χ²(6) 0.99999 ≈ 33
}

TEST(Ransac, NoiseFreeDataIsRecoveredExactlyAndIterationsAdapt) {
  const Scene s = make_scene(12, 100, 0.0, false);
  RansacOptions o;
  const RansacResult r = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma, o);
  ASSERT_TRUE(r.measurement.ok());
  EXPECT_LT((r.T_ref_cur.p - s.T_ref_cur.p).norm(), 1e-9);
  EXPECT_LT(rotation_angle(r.T_ref_cur.q, s.T_ref_cur.q), 1e-9);
  EXPECT_EQ(r.measurement.inliers, 100);
  EXPECT_LE(r.iterations, o.min_iterations + 5);  // all inliers: the adaptive count drops to the minimum
  const Scene s2 = make_scene(13, 300, 0.6);
  const RansacResult r2 = ransac_rigid_motion(s2.x_ref, s2.x_cur, s2.sigma, o);
  ASSERT_TRUE(r2.measurement.ok());
  EXPECT_GT(r2.iterations, r.iterations);
}

TEST(Ransac, PaperRefitGivesTheSameMotion) {
  const Scene s = make_scene(14, 200, 0.3);
  RansacOptions o;
  const RansacResult a = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma, o);
  o.refit.method = AbsoluteOrientationMethod::PaperAdjustment;
  const RansacResult b = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma, o);
  ASSERT_TRUE(a.measurement.ok() && b.measurement.ok());
  // Weighted least squares either way: the same optimum up to solver tolerance.
  EXPECT_LT((a.T_ref_cur.p - b.T_ref_cur.p).norm(), 1e-6);
  EXPECT_LT(rotation_angle(a.T_ref_cur.q, b.T_ref_cur.q), 1e-6);
}

TEST(Ransac, FailuresCarryStatusAndReasonNeverNaN) {
  // Too few matches.
  Scene s = make_scene(15, 4, 0.0);
  RansacResult r = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma);
  EXPECT_EQ(r.measurement.status, PoseMeasurement::Status::TooFewMatches);
  EXPECT_FALSE(r.measurement.reason.empty());
  // Collinear points.
  std::vector<Vec3> a, b;
  std::vector<double> sig;
  for (int i = 0; i < 50; ++i) {
    a.push_back(Vec3(0.02 * i, 0.01 * i, 1.0 + 0.03 * i));
    b.push_back(a.back() + Vec3(0.1, 0, 0));
    sig.push_back(0.002);
  }
  r = ransac_rigid_motion(a, b, sig);
  EXPECT_EQ(r.measurement.status, PoseMeasurement::Status::Degenerate);
  EXPECT_NE(r.measurement.reason.find("collinear"), std::string::npos) << r.measurement.reason;
  EXPECT_TRUE(r.measurement.p.allFinite() && r.measurement.q.coeffs().allFinite());
  // Pure noise: too few inliers.
  s = make_scene(16, 100, 1.0);
  r = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma);
  EXPECT_EQ(r.measurement.status, PoseMeasurement::Status::TooFewInliers) << r.measurement.reason;
  // NaN pairs are ignored, not propagated.
  s = make_scene(17, 100, 0.0);
  s.x_ref[3].x() = std::numeric_limits<double>::quiet_NaN();
  s.sigma[5] = std::numeric_limits<double>::infinity();
  r = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma);
  ASSERT_TRUE(r.measurement.ok()) << r.measurement.reason;
  EXPECT_FALSE(r.inlier[3]);
  EXPECT_TRUE(r.measurement.cov.allFinite());
  // Mismatched sizes.
  s.sigma.pop_back();
  r = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma);
  EXPECT_FALSE(r.measurement.ok());
}

TEST(Ransac, RunsRepeatWithTheSameSeed) {
  const Scene s = make_scene(18, 200, 0.4);
  const RansacResult a = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma);
  const RansacResult b = ransac_rigid_motion(s.x_ref, s.x_cur, s.sigma);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.T_ref_cur.p, b.T_ref_cur.p);
}

TEST(PoseCovariance, MatchesTheMonteCarloSpreadOfTheFit) {
  // Fit the same scene under 300 noise draws: the sample covariance of the errors should match the prediction.
  const Scene clean = make_scene(19, 60, 0.0, false);
  std::mt19937_64 rng(20);
  std::normal_distribution<double> g(0, 1);
  std::vector<Vec6> errs;
  Mat6 predicted = Mat6::Zero();
  const int draws = 300;
  for (int k = 0; k < draws; ++k) {
    std::vector<Vec3> xr = clean.x_ref;
    for (size_t i = 0; i < xr.size(); ++i) xr[i] += clean.sigma[i] * Vec3(g(rng), g(rng), g(rng));
    std::vector<double> w;
    for (double s : clean.sigma) w.push_back(1 / (s * s));
    const AbsoluteOrientationResult fit = umeyama(clean.x_cur, xr, false, w);
    ASSERT_TRUE(fit.ok);
    const Pose T(Quat(fit.transform.R), fit.transform.t);
    errs.push_back(clean.T_ref_cur.boxminus(T));
    predicted += *rigid_fit_covariance(T, xr, clean.x_cur, clean.sigma, false) / draws;
  }
  Mat6 sample = Mat6::Zero();
  for (const auto& e : errs) sample += e * e.transpose() / draws;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(std::sqrt(sample(i, i)), std::sqrt(predicted(i, i)), 0.15 * std::sqrt(predicted(i, i)));
}

}  // namespace
}  // namespace vinav

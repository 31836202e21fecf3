// Absolute orientation: Umeyama, the paper's four-point step and Φ-Ω-K similarity adjustment.
#include <gtest/gtest.h>

#include <random>

#include "test_utils.h"
#include "vinav/frontend/absolute_orientation.h"
#include "vinav/sensors/geometry.h"

namespace vinav {
namespace {

struct Problem {
  std::vector<Vec3> src, dst;
  SimilarityTransform truth;
};

Problem random_problem(std::mt19937_64& rng, bool with_scale, int n = 40, double noise = 0.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Problem p;
  Vec3 axis(g(rng), g(rng), g(rng));
  p.truth.R = so3_exp_matrix(axis.normalized() * 3.1 * std::abs(u(rng)));
  p.truth.t = Vec3(u(rng), u(rng), u(rng)) * 3.0;
  p.truth.scale = with_scale ? std::exp(u(rng)) : 1.0;
  for (int i = 0; i < n; ++i) {
    const Vec3 x(u(rng) * 2, u(rng) * 2, 2 + u(rng));
    p.src.push_back(x);
    p.dst.push_back(p.truth.apply(x) + noise * Vec3(g(rng), g(rng), g(rng)));
  }
  return p;
}

void expect_transform_near(const SimilarityTransform& a, const SimilarityTransform& b, double tol) {
  EXPECT_LT((a.R - b.R).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((a.t - b.t).cwiseAbs().maxCoeff(), tol);
  EXPECT_NEAR(a.scale, b.scale, tol);
}

/// Umeyama (rigid, or with scale) on 200 seeded random exact problems recovers each truth, with a proper rotation.
void expect_umeyama_recovers_random(unsigned seed, bool with_scale) {
  std::mt19937_64 rng(seed);
  for (int k = 0; k < 200; ++k) {
    const Problem p = random_problem(rng, with_scale);
    const AbsoluteOrientationResult r = umeyama(p.src, p.dst, with_scale);
    ASSERT_TRUE(r.ok) << r.reason;
    expect_transform_near(r.transform, p.truth, 1e-9);
    EXPECT_NEAR(r.transform.R.determinant(), 1.0, 1e-12);
  }
}

TEST(AbsoluteOrientation, UmeyamaRecoversRandomRigidTransforms) { expect_umeyama_recovers_random(1, false); }

TEST(AbsoluteOrientation, UmeyamaRecoversRandomSimilarities) { expect_umeyama_recovers_random(2, true); }

TEST(AbsoluteOrientation, UmeyamaIsReflectionSafeOnMirroredData) {
  // dst is a mirror image of src: the best proper rotation must still have det +1.
  std::mt19937_64 rng(3);
  Problem p = random_problem(rng, false, 20);
  for (auto& x : p.dst) x.x() = -x.x();
  const AbsoluteOrientationResult r = umeyama(p.src, p.dst, false);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.transform.R.determinant(), 1.0, 1e-12);
  EXPECT_GT(r.rmse, 0.01);
}

TEST(AbsoluteOrientation, ThreePointsAreEnoughAndTwoAreNot) {
  std::mt19937_64 rng(4);
  const Problem p = random_problem(rng, false, 3);
  const AbsoluteOrientationResult r = umeyama(p.src, p.dst, false);
  ASSERT_TRUE(r.ok) << r.reason;
  expect_transform_near(r.transform, p.truth, 1e-9);
  const std::vector<Vec3> two_a(p.src.begin(), p.src.begin() + 2), two_b(p.dst.begin(), p.dst.begin() + 2);
  const AbsoluteOrientationResult bad = umeyama(two_a, two_b, false);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.reason.find("too few"), std::string::npos) << bad.reason;
}

TEST(AbsoluteOrientation, CollinearAndNonFiniteInputFailWithReason) {
  std::vector<Vec3> line, line2;
  for (int i = 0; i < 10; ++i) line.push_back(Vec3(i, 2 * i, 1)), line2.push_back(Vec3(i, 2 * i, 1) + Vec3(1, 0, 0));
  for (auto method : {AbsoluteOrientationMethod::ClosedForm, AbsoluteOrientationMethod::PaperAdjustment,
                      AbsoluteOrientationMethod::FourPoint}) {
    AbsoluteOrientationOptions o;
    o.method = method;
    const AbsoluteOrientationResult r = estimate_absolute_orientation(line, line2, o);
    EXPECT_FALSE(r.ok) << to_string(method);
    EXPECT_NE(r.reason.find("collinear"), std::string::npos) << r.reason;
    EXPECT_TRUE(r.transform.R.allFinite());
  }
  std::vector<Vec3> a = {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)}, b = a;
  b[1].x() = std::numeric_limits<double>::quiet_NaN();
  const AbsoluteOrientationResult r = umeyama(a, b, false);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("non-finite"), std::string::npos);
}

TEST(AbsoluteOrientation, PaperVariantsAgreeWithClosedFormOnNoiseFreeData) {
  std::mt19937_64 rng(5);
  for (bool with_scale : {false, true}) {
    for (int k = 0; k < 100; ++k) {
      const Problem p = random_problem(rng, with_scale);
      AbsoluteOrientationOptions o;
      o.estimate_scale = with_scale;
      const AbsoluteOrientationResult closed = estimate_absolute_orientation(p.src, p.dst, o);
      o.method = AbsoluteOrientationMethod::FourPoint;
      const AbsoluteOrientationResult four = estimate_absolute_orientation(p.src, p.dst, o);
      o.method = AbsoluteOrientationMethod::PaperAdjustment;
      const AbsoluteOrientationResult paper = estimate_absolute_orientation(p.src, p.dst, o);
      ASSERT_TRUE(closed.ok && four.ok && paper.ok) << four.reason << paper.reason;
      expect_transform_near(four.transform, closed.transform, 1e-9);
      expect_transform_near(paper.transform, closed.transform, 1e-9);
      expect_transform_near(paper.transform, p.truth, 1e-9);
    }
  }
}

TEST(AbsoluteOrientation, PaperAdjustmentConvergesFromAPoorStartAndMatchesClosedFormUnderNoise) {
  std::mt19937_64 rng(6);
  const Problem p = random_problem(rng, true, 200, 0.01);
  AbsoluteOrientationOptions o;
  o.estimate_scale = true;
  const AbsoluteOrientationResult closed = umeyama(p.src, p.dst, true);
  SimilarityTransform start = closed.transform;
  start.R = so3_exp_matrix(Vec3(0.3, -0.2, 0.25)) * start.R;  // ~25° off
  start.t += Vec3(0.3, -0.2, 0.1);
  start.scale *= 1.2;
  const AbsoluteOrientationResult adj = paper_similarity_adjustment(p.src, p.dst, start, o);
  ASSERT_TRUE(adj.ok) << adj.reason;
  EXPECT_GT(adj.iterations, 2);
  // Both minimise the same sum of squares: the same optimum (to solver precision), the same RMS.
  expect_transform_near(adj.transform, closed.transform, 1e-7);
  EXPECT_NEAR(adj.rmse, closed.rmse, 1e-12);
}

TEST(AbsoluteOrientation, PhiOmegaKappaIsTheProductOfAxisRotations) {
  const Mat3 R = rotation_phi_omega_kappa(0.1, -0.2, 0.3);
  const Mat3 expected = so3_exp_matrix(Vec3(0, 0.1, 0)) * so3_exp_matrix(Vec3(-0.2, 0, 0)) *
                        so3_exp_matrix(Vec3(0, 0, 0.3));
  EXPECT_LT((R - expected).cwiseAbs().maxCoeff(), 1e-15);
  // Near the Φ-Ω-K singularity (Ω = 90°) the adjustment still converges: its angles are corrections.
  std::mt19937_64 rng(7);
  Problem p = random_problem(rng, false);
  p.truth.R = rotation_phi_omega_kappa(0.4, M_PI / 2, -0.7);
  for (size_t i = 0; i < p.src.size(); ++i) p.dst[i] = p.truth.apply(p.src[i]);
  AbsoluteOrientationOptions o;
  o.method = AbsoluteOrientationMethod::PaperAdjustment;
  const AbsoluteOrientationResult r = estimate_absolute_orientation(p.src, p.dst, o);
  ASSERT_TRUE(r.ok);
  expect_transform_near(r.transform, p.truth, 1e-9);
}

TEST(AbsoluteOrientation, WeightsDownWeightAnOutlier) {
  std::mt19937_64 rng(8);
  Problem p = random_problem(rng, false, 30);
  p.dst[0] += Vec3(1, 1, 1);
  std::vector<double> w(p.src.size(), 1.0);
  w[0] = 0.0;
  const AbsoluteOrientationResult r = umeyama(p.src, p.dst, false, w);
  ASSERT_TRUE(r.ok);
  expect_transform_near(r.transform, p.truth, 1e-9);
  AbsoluteOrientationOptions o;
  o.method = AbsoluteOrientationMethod::PaperAdjustment;
  const AbsoluteOrientationResult adj = paper_similarity_adjustment(p.src, p.dst, r.transform, o, w);
  ASSERT_TRUE(adj.ok);
  expect_transform_near(adj.transform, p.truth, 1e-9);
}

TEST(AbsoluteOrientation, OptionsValidateAndMethodNamesRoundTrip) {
  test::expect_options_validation<AbsoluteOrientationOptions>(
      {{"max_iterations", [](AbsoluteOrientationOptions& o) { o.max_iterations = 0; }}});
  for (auto m : {AbsoluteOrientationMethod::ClosedForm, AbsoluteOrientationMethod::PaperAdjustment,
                 AbsoluteOrientationMethod::FourPoint}) {
    AbsoluteOrientationMethod back;
    ASSERT_TRUE(parse_absolute_orientation_method(to_string(m), &back));
    EXPECT_EQ(back, m);
  }
  AbsoluteOrientationMethod m;
  EXPECT_FALSE(parse_absolute_orientation_method("horn", &m));
}

}  // namespace
}  // namespace vinav

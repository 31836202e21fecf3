// Tests of the keyframe chain covariances: propagation along parents, absolute = keyframe ∘ frame, relative through
// the common keyframe (shared uncertainty cancels), and the visual odometry's use of it on real frames.
#include "vinav/frontend/pose_chain.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

namespace vinav {
namespace {

Mat6 diag(double sp, double sr) {
  Vec6 d;
  d << Vec3::Constant(sp * sp), Vec3::Constant(sr * sr);
  return d.asDiagonal();
}

struct ThreeKeyframes {
  KeyframeChain chain;
  Pose T_w_0, T_0_1, T_1_2;
  ChainLink k1, k2;
  explicit ThreeKeyframes(double shared_fraction = 0.0) : chain(shared_fraction) {
    T_0_1 = Pose(so3_exp(Vec3(0.0, 0.1, 0.05)), Vec3(0.3, 0.0, 0.1));
    T_1_2 = Pose(so3_exp(Vec3(0.02, -0.2, 0.0)), Vec3(0.25, 0.05, -0.1));
    ChainLink root;
    root.becomes_keyframe = 0;
    chain.add(root, T_w_0, Mat6::Zero());
    k1 = ChainLink{0, T_0_1, diag(0.01, 0.005), 1, {}};
    chain.add(k1, T_w_0 * T_0_1);
    k2 = ChainLink{1, T_1_2, diag(0.02, 0.004), 2, {}};
    chain.add(k2, T_w_0 * T_0_1 * T_1_2);
  }
};

TEST(KeyframeChain, KeyframeCovarianceGrowsAlongTheChain) {
  ThreeKeyframes c;
  const Mat6 c1 = c.chain.keyframe_covariance(1), c2 = c.chain.keyframe_covariance(2);
  EXPECT_LT((c1 - compose_covariance(c.T_w_0, Mat6::Zero(), c.T_0_1, c.k1.cov_kf_c)).norm(), 1e-15);
  EXPECT_LT((c2 - compose_covariance(c.T_w_0 * c.T_0_1, c1, c.T_1_2, c.k2.cov_kf_c)).norm(), 1e-15);
  EXPECT_GT(c2.trace(), c1.trace());
}

TEST(KeyframeChain, AbsoluteIsTheKeyframeComposedWithTheFrame) {
  ThreeKeyframes c;
  const ChainLink f{2, Pose(Quat::Identity(), Vec3(0.05, 0, 0)), diag(0.003, 0.001), -1, {}};
  const Mat6 expected =
      compose_covariance(c.T_w_0 * c.T_0_1 * c.T_1_2, c.chain.keyframe_covariance(2), f.T_kf_c, f.cov_kf_c);
  EXPECT_LT((c.chain.absolute_covariance(f) - expected).norm(), 1e-15);
}

TEST(KeyframeChain, RelativeCancelsWhatBothFramesShare) {
  ThreeKeyframes c;
  // Two frames on keyframe 2: their motion does not depend on keyframe 2's (large) world covariance.
  const ChainLink a{2, Pose(Quat::Identity(), Vec3(0.05, 0, 0)), diag(0.003, 0.001), -1, {}};
  const ChainLink b{2, Pose(so3_exp(Vec3(0, 0.02, 0)), Vec3(0.09, 0.01, 0)), diag(0.004, 0.001), -1, {}};
  const Mat6 expected = compose_covariance(a.T_kf_c.inverse(), inverse_covariance(a.T_kf_c, a.cov_kf_c), b.T_kf_c,
                                           b.cov_kf_c);
  EXPECT_LT((c.chain.relative_covariance(a, b) - expected).norm(), 1e-15);
  EXPECT_LT(c.chain.relative_covariance(a, b).trace(), c.chain.absolute_covariance(a).trace());
  // A frame that became keyframe 2, and a frame tracked from it: exactly the latter's edge.
  EXPECT_LT((c.chain.relative_covariance(c.k2, a) - a.cov_kf_c).norm(), 1e-15);
  // Frames on keyframes 1 and 2 (2's parent is 1): 1 → 2's edge enters, 0 → 1's does not.
  const ChainLink on1{1, Pose(), diag(0.003, 0.001), -1, {}};
  const Mat6 via = compose_covariance(Pose(), inverse_covariance(Pose(), on1.cov_kf_c), c.T_1_2 * a.T_kf_c,
                                      compose_covariance(c.T_1_2, c.k2.cov_kf_c, a.T_kf_c, a.cov_kf_c));
  EXPECT_LT((c.chain.relative_covariance(on1, a) - via).norm(), 1e-15);
}

TEST(KeyframeChain, TheKeyframesSharedShareCancelsBetweenFramesOnIt) {
  ThreeKeyframes plain;
  // The same chain, 60 % of each edge's covariance its keyframe's point error.
  const KeyframeChain shared = ThreeKeyframes(0.6).chain;
  const ChainLink a{2, Pose(Quat::Identity(), Vec3(0.05, 0, 0)), diag(0.003, 0.001), -1, {}};
  const ChainLink b{2, Pose(so3_exp(Vec3(0, 0.02, 0)), Vec3(0.09, 0.01, 0)), diag(0.004, 0.001), -1, {}};
  // Absolute covariances do not change: every share is still an error of the frame's pose.
  EXPECT_LT((shared.absolute_covariance(a) - plain.chain.absolute_covariance(a)).norm(), 1e-15);
  // Two frames on keyframe 2: only their own 40 % counts.
  const Mat6 own = compose_covariance(a.T_kf_c.inverse(), inverse_covariance(a.T_kf_c, 0.4 * a.cov_kf_c), b.T_kf_c,
                                      0.4 * b.cov_kf_c);
  EXPECT_LT((shared.relative_covariance(a, b) - own).norm(), 1e-15);
  // The keyframe itself and a frame tracked from it: nothing on the keyframe's side to cancel with.
  EXPECT_LT((shared.relative_covariance(plain.k2, a) - a.cov_kf_c).norm(), 1e-15);
  // A frame on keyframe 1 and one on keyframe 2 (2's edge measured against 1): both edges into 1 count 40 %, the
  // edge from 2 in full.
  const ChainLink on1{1, Pose(), diag(0.003, 0.001), -1, {}};
  const Mat6 via = compose_covariance(Pose(), inverse_covariance(Pose(), 0.4 * on1.cov_kf_c), plain.T_1_2 * a.T_kf_c,
                                      compose_covariance(plain.T_1_2, 0.4 * plain.k2.cov_kf_c, a.T_kf_c, a.cov_kf_c));
  EXPECT_LT((shared.relative_covariance(on1, a) - via).norm(), 1e-15);
  EXPECT_THROW(KeyframeChain(1.0), std::invalid_argument);
  EXPECT_THROW(KeyframeChain(-0.1), std::invalid_argument);
}

Vec6 draw(std::mt19937& rng, const Mat6& cov) {
  std::normal_distribution<double> n01;
  Vec6 z;
  for (int i = 0; i < 6; ++i) z[i] = n01(rng);
  return Eigen::LLT<Mat6>(cov).matrixL() * z;
}

Mat63 some_shift(double scale, int seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<double> n01;
  Mat63 S;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 3; ++j) S(i, j) = scale * n01(rng);
  return S;
}

// The depth-field terms against a Monte Carlo of the chain itself: one error per keyframe (n0, n1), entering every
// edge it was named in, plus each edge's own error. Keyframe 1 was refined against keyframe 0's points; frames a
// and b both against keyframe 1's and a also against keyframe 0's.
TEST(KeyframeChain, DepthFieldTermsMatchMonteCarloOfOneErrorPerKeyframe) {
  KeyframeChain chain;
  const Pose T_w_0(so3_exp(Vec3(0.1, -0.2, 0.3)), Vec3(1.0, 2.0, 0.5));
  const Pose T_0_1(so3_exp(Vec3(0.0, 0.1, 0.05)), Vec3(0.3, 0.0, 0.1));
  ChainLink root;
  root.becomes_keyframe = 0;
  chain.add(root, T_w_0, Mat6::Zero());
  ChainLink k1{0, T_0_1, diag(0.004, 0.002), 1, {{0, some_shift(0.004, 1)}}};
  chain.add(k1, T_w_0 * T_0_1);
  ChainLink a{1, Pose(so3_exp(Vec3(0.02, -0.1, 0.0)), Vec3(0.2, 0.05, -0.1)), diag(0.003, 0.001), -1,
              {{1, some_shift(0.003, 2)}, {0, some_shift(0.002, 3)}}};
  ChainLink b{1, Pose(so3_exp(Vec3(-0.05, 0.08, 0.02)), Vec3(0.25, -0.04, 0.05)), diag(0.002, 0.002), -1,
              {{1, some_shift(0.003, 4)}}};
  const Mat6 rel = chain.relative_covariance(a, b), abs_a = chain.absolute_covariance(a);
  // Without the terms the chain is the white one (the tests above).
  ChainLink a0 = a, b0 = b;
  a0.depth_field.clear();
  b0.depth_field.clear();
  KeyframeChain white;
  white.add(root, T_w_0, Mat6::Zero());
  ChainLink k10 = k1;
  k10.depth_field.clear();
  white.add(k10, T_w_0 * T_0_1);
  EXPECT_GT((rel - white.relative_covariance(a0, b0)).norm(), 0.3 * rel.norm());

  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  const int N = 40000;
  Mat6 mc_rel = Mat6::Zero(), mc_abs = Mat6::Zero();
  const Pose T_a_b = a.T_kf_c.inverse() * b.T_kf_c, T_w_a = T_w_0 * T_0_1 * a.T_kf_c;
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d n0(n01(rng), n01(rng), n01(rng)), n1(n01(rng), n01(rng), n01(rng));
    const Pose T01 = T_0_1.boxplus(draw(rng, k1.cov_kf_c) + k1.depth_field[0].S * n0);
    const Pose T1a = a.T_kf_c.boxplus(draw(rng, a.cov_kf_c) + a.depth_field[0].S * n1 + a.depth_field[1].S * n0);
    const Pose T1b = b.T_kf_c.boxplus(draw(rng, b.cov_kf_c) + b.depth_field[0].S * n1);
    const Vec6 e_rel = T_a_b.boxminus(T1a.inverse() * T1b), e_abs = T_w_a.boxminus(T_w_0 * T01 * T1a);
    mc_rel += e_rel * e_rel.transpose() / N;
    mc_abs += e_abs * e_abs.transpose() / N;
  }
  EXPECT_LT((rel - mc_rel).norm(), 0.04 * rel.norm()) << rel << "\n\n" << mc_rel;
  EXPECT_LT((abs_a - mc_abs).norm(), 0.04 * abs_a.norm()) << abs_a << "\n\n" << mc_abs;
}

// Two frames at one pose on one keyframe, shifted alike by its depth error: the error cancels in their motion.
TEST(KeyframeChain, ADepthErrorBothFramesShareCancelsInTheirMotion) {
  ThreeKeyframes c;
  ChainLink a{2, Pose(so3_exp(Vec3(0.0, 0.1, 0.0)), Vec3(0.1, 0.0, 0.0)), diag(0.003, 0.001), -1,
              {{2, some_shift(0.01, 5)}}};
  ChainLink a_white = a;
  a_white.depth_field.clear();
  EXPECT_LT((c.chain.relative_covariance(a, a) - c.chain.relative_covariance(a_white, a_white)).norm(), 1e-15);
  EXPECT_GT((c.chain.absolute_covariance(a) - c.chain.absolute_covariance(a_white)).norm(), 1e-5);
}

TEST(KeyframeChain, AFramesOwnCovarianceIsItsEdgeWithoutTheKeyframesShare) {
  ThreeKeyframes c(0.6);
  const ChainLink frame{2, Pose(so3_exp(Vec3(0.1, 0, 0)), Vec3(0.1, 0.0, 0.02)), diag(0.01, 0.003), -1, {}};
  const Pose T_w_c = c.T_w_0 * c.T_0_1 * c.T_1_2 * frame.T_kf_c;
  const Mat6 own = frame_own_covariance(T_w_c, frame, 0.6);
  EXPECT_LT((own - compose_covariance(T_w_c * frame.T_kf_c.inverse(), Mat6::Zero(), frame.T_kf_c,
                                      0.4 * frame.cov_kf_c)).norm(), 1e-15);
  // Less than the absolute covariance in every direction: the rest is the keyframes' error, shared.
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat6>(c.chain.absolute_covariance(frame) - own).eigenvalues().minCoeff(),
            0.0);
  // A keyframe's error is inherited by the frames tracked from it, and a root defines the world: none is their own.
  EXPECT_EQ(frame_own_covariance(T_w_c, c.k2, 0.6), Mat6::Zero());
  EXPECT_EQ(frame_own_covariance(T_w_c, ChainLink{}, 0.6), Mat6::Zero());
}

TEST(KeyframeChain, UnknownKeyframeThrowsAndIdsAreUnique) {
  ThreeKeyframes c;
  EXPECT_THROW(c.chain.absolute_covariance(ChainLink{7, Pose(), Mat6::Zero(), -1, {}}), std::out_of_range);
  EXPECT_THROW(c.chain.add(c.k2, Pose()), std::invalid_argument);
}

}  // namespace
}  // namespace vinav

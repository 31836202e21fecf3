// Tests of the keyframe chain covariances: propagation along parents, absolute = keyframe ∘ frame, relative through
// the common keyframe (shared uncertainty cancels), and the visual odometry's use of it on real frames.
#include "vinav/frontend/pose_chain.h"

#include <gtest/gtest.h>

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
    k1 = ChainLink{0, T_0_1, diag(0.01, 0.005), 1};
    chain.add(k1, T_w_0 * T_0_1);
    k2 = ChainLink{1, T_1_2, diag(0.02, 0.004), 2};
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
  const ChainLink f{2, Pose(Quat::Identity(), Vec3(0.05, 0, 0)), diag(0.003, 0.001), -1};
  const Mat6 expected =
      compose_covariance(c.T_w_0 * c.T_0_1 * c.T_1_2, c.chain.keyframe_covariance(2), f.T_kf_c, f.cov_kf_c);
  EXPECT_LT((c.chain.absolute_covariance(f) - expected).norm(), 1e-15);
}

TEST(KeyframeChain, RelativeCancelsWhatBothFramesShare) {
  ThreeKeyframes c;
  // Two frames on keyframe 2: their motion does not depend on keyframe 2's (large) world covariance.
  const ChainLink a{2, Pose(Quat::Identity(), Vec3(0.05, 0, 0)), diag(0.003, 0.001), -1};
  const ChainLink b{2, Pose(so3_exp(Vec3(0, 0.02, 0)), Vec3(0.09, 0.01, 0)), diag(0.004, 0.001), -1};
  const Mat6 expected = compose_covariance(a.T_kf_c.inverse(), inverse_covariance(a.T_kf_c, a.cov_kf_c), b.T_kf_c,
                                           b.cov_kf_c);
  EXPECT_LT((c.chain.relative_covariance(a, b) - expected).norm(), 1e-15);
  EXPECT_LT(c.chain.relative_covariance(a, b).trace(), c.chain.absolute_covariance(a).trace());
  // A frame that became keyframe 2, and a frame tracked from it: exactly the latter's edge.
  EXPECT_LT((c.chain.relative_covariance(c.k2, a) - a.cov_kf_c).norm(), 1e-15);
  // Frames on keyframes 1 and 2 (2's parent is 1): 1 → 2's edge enters, 0 → 1's does not.
  const ChainLink on1{1, Pose(), diag(0.003, 0.001), -1};
  const Mat6 via = compose_covariance(Pose(), inverse_covariance(Pose(), on1.cov_kf_c), c.T_1_2 * a.T_kf_c,
                                      compose_covariance(c.T_1_2, c.k2.cov_kf_c, a.T_kf_c, a.cov_kf_c));
  EXPECT_LT((c.chain.relative_covariance(on1, a) - via).norm(), 1e-15);
}

TEST(KeyframeChain, TheKeyframesSharedShareCancelsBetweenFramesOnIt) {
  ThreeKeyframes plain;
  // The same chain, 60 % of each edge's covariance its keyframe's point error.
  const KeyframeChain shared = ThreeKeyframes(0.6).chain;
  const ChainLink a{2, Pose(Quat::Identity(), Vec3(0.05, 0, 0)), diag(0.003, 0.001), -1};
  const ChainLink b{2, Pose(so3_exp(Vec3(0, 0.02, 0)), Vec3(0.09, 0.01, 0)), diag(0.004, 0.001), -1};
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
  const ChainLink on1{1, Pose(), diag(0.003, 0.001), -1};
  const Mat6 via = compose_covariance(Pose(), inverse_covariance(Pose(), 0.4 * on1.cov_kf_c), plain.T_1_2 * a.T_kf_c,
                                      compose_covariance(plain.T_1_2, 0.4 * plain.k2.cov_kf_c, a.T_kf_c, a.cov_kf_c));
  EXPECT_LT((shared.relative_covariance(on1, a) - via).norm(), 1e-15);
  EXPECT_THROW(KeyframeChain(1.0), std::invalid_argument);
  EXPECT_THROW(KeyframeChain(-0.1), std::invalid_argument);
}

TEST(KeyframeChain, UnknownKeyframeThrowsAndIdsAreUnique) {
  ThreeKeyframes c;
  EXPECT_THROW(c.chain.absolute_covariance(ChainLink{7, Pose(), Mat6::Zero(), -1}), std::out_of_range);
  EXPECT_THROW(c.chain.add(c.k2, Pose()), std::invalid_argument);
}

}  // namespace
}  // namespace vinav

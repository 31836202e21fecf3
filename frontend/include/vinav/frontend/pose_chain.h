// Uncertainty of visual-odometry poses along the keyframe chain (DESIGN.md "VO covariance"): each keyframe carries
// the covariance of its pose, propagated from the keyframe it was tracked from; a frame's absolute covariance is its
// keyframe's composed with the frame-to-keyframe one; a relative motion's covariance is that of the motion itself,
// through the two frames' nearest common keyframe (what both share cancels). First order on SE(3), [dp; dθ]
// (vinav/sensors/geometry.h: compose_covariance, inverse_covariance); the errors of different edges are taken as
// independent, except the part of an edge's error that comes from its keyframe's own points (shared_fraction):
// every frame tracked from one keyframe sees the same point error, so in the motion between two of them it cancels.
#pragma once

#include <vector>

#include "vinav/sensors/geometry.h"

namespace vinav {

/// How one frame's pose was measured: against keyframe `keyframe` (its id), T_kf_c with covariance cov_kf_c.
struct ChainLink {
  int keyframe = -1;                     ///< id of the keyframe it was tracked from; -1 = the chain's root frame
  Pose T_kf_c;                           ///< the measured pose relative to that keyframe
  Mat6 cov_kf_c = Mat6::Zero();          ///< [dp; dθ] covariance of T_kf_c (dp in the keyframe's frame)
  int becomes_keyframe = -1;             ///< id of the keyframe this frame became, -1 when it did not
};

class KeyframeChain {
 public:
  /// shared_fraction: the share of each frame-to-keyframe covariance that is the keyframe's point error, common to
  /// every edge measured against that keyframe (0 = every edge's error its own).
  explicit KeyframeChain(double shared_fraction = 0.0);
  /// Records a frame: when it becomes a keyframe (link.becomes_keyframe ≥ 0) its node is added, with the parent
  /// link.keyframe (or as a root with T_w_c and cov_w when link.keyframe < 0). Ids must be new.
  void add(const ChainLink& link, const Pose& T_w_c, const Mat6& cov_w = Mat6::Zero());
  bool has(int keyframe_id) const;
  /// Covariance of a keyframe's T_w_kf.
  const Mat6& keyframe_covariance(int keyframe_id) const;
  const Pose& keyframe_pose(int keyframe_id) const;
  /// Covariance of the frame's T_w_c: its keyframe's composed with cov_kf_c (the root's own when it is a root).
  Mat6 absolute_covariance(const ChainLink& frame) const;
  /// Covariance of T_a_b = T_w_a⁻¹ T_w_b through the nearest keyframe c both chains share. When both reach c by an
  /// edge measured against c's points (neither frame is c itself), those two edges count only their own part,
  /// 1 − shared_fraction: c's point error moves both alike.
  Mat6 relative_covariance(const ChainLink& a, const ChainLink& b) const;
  int size() const { return static_cast<int>(nodes_.size()); }
  void clear() { nodes_.clear(); }

 private:
  struct Node {
    int parent = -1;       ///< keyframe id, -1 for a root
    int depth = 0;         ///< edges from the root
    Pose T_parent_kf;      ///< edge from the parent
    Mat6 cov_edge = Mat6::Zero();
    Pose T_w_kf;
    Mat6 cov_w = Mat6::Zero();
  };
  const Node& node(int id) const;
  /// The pose and covariance of `frame` relative to its ancestor keyframe `ancestor` (on its chain); the edge measured
  /// against `ancestor` counts with the factor top_edge_factor.
  void relative_to_ancestor(const ChainLink& frame, int ancestor, double top_edge_factor, Pose* T, Mat6* cov) const;
  double shared_fraction_;
  std::vector<Node> nodes_;     ///< indexed by keyframe id
  std::vector<char> present_;
};

}  // namespace vinav

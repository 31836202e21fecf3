// Uncertainty of visual-odometry poses along the keyframe chain (DESIGN.md "VO covariance"): each keyframe carries
// the covariance of its pose, propagated from the keyframe it was tracked from; a frame's absolute covariance is its
// keyframe's composed with the frame-to-keyframe one; a relative motion's covariance is that of the motion itself,
// through the two frames' nearest common keyframe (what both share cancels). First order on SE(3), [dp; dθ]
// (vinav/sensors/geometry.h: compose_covariance, inverse_covariance); the errors of different edges are taken as
// independent, except the part of an edge's error that comes from its keyframe's own points (shared_fraction):
// every frame tracked from one keyframe sees the same point error, so in the motion between two of them it cancels,
// and each keyframe's per-frame depth error (DepthFieldTerm): one error per keyframe, carried coherently through every
// edge it entered.
#pragma once

#include <vector>

#include "vinav/sensors/geometry.h"

namespace vinav {

using Mat63 = Eigen::Matrix<double, 6, 3>;

/// The shift δξ = S·n of a pose [dp; dθ] caused by keyframe `keyframe`'s depth error, n ~ N(0, I₃) being that
/// error [disparity offset, x tilt, y tilt] in units of its σ (CameraModel::frame_disparity_sigma; depth_field.h).
struct DepthFieldTerm {
  int keyframe = -1;
  Mat63 S = Mat63::Zero();
};
using DepthFieldTerms = std::vector<DepthFieldTerm>;

/// How one frame's pose was measured: against keyframe `keyframe` (its id), T_kf_c with covariance cov_kf_c.
struct ChainLink {
  int keyframe = -1;                     ///< id of the keyframe it was tracked from; -1 = the chain's root frame
  Pose T_kf_c;                           ///< the measured pose relative to that keyframe
  Mat6 cov_kf_c = Mat6::Zero();          ///< [dp; dθ] covariance of T_kf_c (dp in the keyframe's frame)
  int becomes_keyframe = -1;             ///< id of the keyframe this frame became, -1 when it did not
  /// The shift of T_kf_c by the depth error of each keyframe whose points it was refined against (none when the
  /// camera has no frame_disparity_sigma); independent of cov_kf_c.
  DepthFieldTerms depth_field;
};

/// The part of a frame's absolute covariance (T_w_c's [dp; dθ]) that is its own: its frame-to-keyframe error
/// without the keyframe's point share (1 − shared_fraction of cov_kf_c), the keyframe's pose taken as exact. What is
/// left of the absolute covariance is shared with the other frames on that keyframe. Zero for a frame that is a
/// keyframe (link.becomes_keyframe ≥ 0; the frames tracked from it inherit its whole error) or a chain's root.
Mat6 frame_own_covariance(const Pose& T_w_c, const ChainLink& frame, double shared_fraction);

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
  Mat6 keyframe_covariance(int keyframe_id) const;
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
    DepthFieldTerms edge_field;  ///< the edge's depth-field terms
    Pose T_w_kf;
    /// Covariance of T_w_kf without w_field: the edges' own errors and the depth errors of keyframes more than
    /// kCoherentKeyframes older than this one (folded in: they no longer enter new edges, except on a return).
    Mat6 cov_w = Mat6::Zero();
    DepthFieldTerms w_field;     ///< T_w_kf's shift by the newer keyframes' depth errors
  };
  static constexpr int kCoherentKeyframes = 64;
  const Node& node(int id) const;
  /// The pose and covariance of `frame` relative to its ancestor keyframe `ancestor` (on its chain); the edge measured
  /// against `ancestor` counts with the factor top_edge_factor. *field: the depth-field terms of that pose.
  void relative_to_ancestor(const ChainLink& frame, int ancestor, double top_edge_factor, Pose* T, Mat6* cov,
                            DepthFieldTerms* field) const;
  /// T_w_c of a frame and its depth-field terms, through its keyframe.
  DepthFieldTerms absolute_field(const ChainLink& frame) const;
  double shared_fraction_;
  std::vector<Node> nodes_;     ///< indexed by keyframe id
  std::vector<char> present_;
};

}  // namespace vinav

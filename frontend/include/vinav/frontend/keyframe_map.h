// Keyframes of the visual odometry: features, 3-D points and pose, looked up by nearness in pose.
#pragma once

#include <vector>

#include "vinav/frontend/camera_geometry.h"
#include "vinav/frontend/features.h"
#include "vinav/sensors/geometry.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// A frame kept as a reference: its features and, for keypoints with valid depth, world points.
struct Keyframe {
  int id = 0;                                  ///< 0, 1, 2, ... in creation order
  Timestamp t = 0;                             ///< colour stamp
  Pose T_w_c;                                  ///< fixed once the keyframe is made
  FeatureSet features;
  std::vector<KeypointGeometry> geometry;      ///< per keypoint
  std::vector<Vec3> x_w;                       ///< per keypoint: T_w_c · x_c (meaningful where geometry has_depth)
  int points_with_depth = 0;
};

/// Distance between two poses used to rank keyframes: |Δp| + rotation_weight · angle (m, with m/rad weight).
double pose_distance(const Pose& a, const Pose& b, double rotation_weight_m_per_rad);

/// The keyframes, in creation order. max_keyframes > 0 bounds memory: the one farthest in pose from the newest
/// keyframe is forgotten first (so the neighbourhood the camera is in stays whole).
class KeyframeMap {
 public:
  explicit KeyframeMap(int max_keyframes = 0) : max_keyframes_(max_keyframes) {}
  /// Adds a keyframe (fills x_w and points_with_depth from geometry and T_w_c); returns its id.
  int add(Timestamp t, const Pose& T_w_c, FeatureSet features, std::vector<KeypointGeometry> geometry,
          double rotation_weight_m_per_rad);
  /// Indices (into keyframes()) of up to k keyframes nearest to T_w_c, nearest first (ties: newer first).
  std::vector<int> nearest(const Pose& T_w_c, int k, double rotation_weight_m_per_rad) const;
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  const Keyframe& operator[](int index) const { return keyframes_[static_cast<size_t>(index)]; }
  int size() const { return static_cast<int>(keyframes_.size()); }
  bool empty() const { return keyframes_.empty(); }
  int created() const { return next_id_; }
  void clear() { keyframes_.clear(); }

 private:
  int max_keyframes_ = 0;
  int next_id_ = 0;
  std::vector<Keyframe> keyframes_;
};

}  // namespace vinav

// Keyframe storage and nearest-in-pose lookup.
#include "vinav/frontend/keyframe_map.h"

#include <algorithm>

namespace vinav {

double pose_distance(const Pose& a, const Pose& b, double w) {
  return (a.p - b.p).norm() + w * rotation_angle(a.q, b.q);
}

int KeyframeMap::add(Timestamp t, const Pose& T_w_c, FeatureSet features, std::vector<KeypointGeometry> geometry,
                     double w) {
  Keyframe kf;
  kf.id = next_id_++;
  kf.t = t;
  kf.T_w_c = T_w_c;
  kf.features = std::move(features);
  kf.geometry = std::move(geometry);
  kf.x_w.resize(kf.geometry.size(), Vec3::Zero());
  for (size_t i = 0; i < kf.geometry.size(); ++i)
    if (kf.geometry[i].has_depth) {
      kf.x_w[i] = T_w_c * kf.geometry[i].x_c;
      ++kf.points_with_depth;
    }
  keyframes_.push_back(std::move(kf));
  if (max_keyframes_ > 0 && size() > max_keyframes_) {
    const Pose& newest = keyframes_.back().T_w_c;
    size_t far = 0;
    double far_d = -1;
    for (size_t i = 0; i + 1 < keyframes_.size(); ++i) {
      const double d = pose_distance(keyframes_[i].T_w_c, newest, w);
      if (d > far_d) far_d = d, far = i;
    }
    keyframes_.erase(keyframes_.begin() + static_cast<long>(far));
  }
  return keyframes_.back().id;
}

std::vector<int> KeyframeMap::nearest(const Pose& T_w_c, int k, double w) const {
  std::vector<std::pair<double, int>> d;
  d.reserve(keyframes_.size());
  for (size_t i = 0; i < keyframes_.size(); ++i)
    d.emplace_back(pose_distance(keyframes_[i].T_w_c, T_w_c, w), -static_cast<int>(i));
  const size_t n = std::min(d.size(), static_cast<size_t>(std::max(k, 0)));
  std::partial_sort(d.begin(), d.begin() + static_cast<long>(n), d.end());
  std::vector<int> out;
  for (size_t i = 0; i < n; ++i) out.push_back(-d[i].second);
  return out;
}

}  // namespace vinav

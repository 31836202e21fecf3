// The frames' own error from the second difference of consecutive poses on one keyframe.
#include "vinav/frontend/frame_jitter.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

namespace vinav {

namespace {
constexpr double kChi2_3MedianPerDof = 2.365974 / 3.0;  ///< median of χ²(3) / 3
}

FrameJitter::FrameJitter(const Options& options, double keyframe_shared_fraction)
    : options_(options), own_fraction_(1.0 - keyframe_shared_fraction) {}

void FrameJitter::add(Timestamp t, const ChainLink& link) {
  const Frame f{t, link.keyframe, link.T_kf_c.p, link.cov_kf_c.topLeftCorner<3, 3>()};
  if (link.keyframe < 0) {
    break_sequence();
    return;
  }
  const Frame &a = last_[0], &b = last_[1];
  const double ab = (b.t - a.t) * 1e-9, bc = (t - b.t) * 1e-9;
  if (have_ == 2 && a.keyframe == f.keyframe && b.keyframe == f.keyframe && bc <= options_.max_spacing_s &&
      ab <= options_.max_spacing_s && std::abs(bc - ab) <= 0.2 * std::max(ab, bc)) {
    const Vec3 d = f.p - 2.0 * b.p + a.p;
    const Mat3 S = own_fraction_ * (a.C + 4.0 * b.C + f.C);
    const Eigen::LLT<Mat3> llt(S);
    if (llt.info() == Eigen::Success) {
      const double s = d.dot(llt.solve(d)) / 3.0;
      if (std::isfinite(s)) {
        samples_.push_back(s);
        if (static_cast<int>(samples_.size()) > options_.window) samples_.pop_front();
      }
    }
    if (static_cast<int>(samples_.size()) >= options_.min_samples) {
      std::vector<double> v(samples_.begin(), samples_.end());
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      ratio_ = v[v.size() / 2] / kChi2_3MedianPerDof;
    }
  }
  // Shift the history: f becomes the newest of the last two.
  last_[0] = last_[1];
  last_[1] = f;
  have_ = std::min(have_ + 1, 2);
}

}  // namespace vinav

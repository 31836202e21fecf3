// A run-time check of the VO's covariance without ground truth. At a frame rate where the camera's motion is smooth
// over three frames, the second difference of three consecutive frames' positions on one keyframe,
// p_c − 2·p_b + p_a (in the keyframe's frame), is the frames' own error: the true motion's part is small, and the
// keyframe's share of the error cancels. Against the chain's prediction S = (1 − f)(C_a + 4·C_b + C_c) of its
// covariance, dᵀS⁻¹d / 3 follows χ²(3)/3 when the covariance is right. The median over the last frames, divided by
// χ²(3)/3's median, estimates how many times larger the frames' error variance is than the covariance says: the
// temporal counterpart of the refinement's a-posteriori variance of unit weight.
#pragma once

#include <deque>

#include "vinav/frontend/pose_chain.h"
#include "vinav/sensors/types.h"

namespace vinav {

class FrameJitter {
 public:
  struct Options {
    double min_ratio = 4.0;       ///< the scale is applied only from this ratio on (0 = never); below it, 1
    int min_samples = 30;         ///< no estimate (ratio 1) with fewer
    int window = 300;             ///< the median is over the last this many samples
    double max_spacing_s = 0.05;  ///< frames farther apart give no sample (the motion is no longer smooth over three)
  };
  FrameJitter(const Options& options, double keyframe_shared_fraction);
  /// Feeds a good frame's link at stamp t (cov_kf_c as the chain would take it without this scale). Three
  /// consecutive, evenly spaced frames on one keyframe give a sample.
  void add(Timestamp t, const ChainLink& link);
  /// The next frame does not follow the last one (a failed frame, a new segment).
  void break_sequence() { have_ = 0; }
  /// The estimate: median / χ²(3)/3's median over the window; 1 before min_samples.
  double ratio() const { return ratio_; }
  /// What the VO multiplies its frame-to-keyframe covariance by: ratio() from min_ratio on, else 1.
  double scale() const { return options_.min_ratio > 0 && ratio_ >= options_.min_ratio ? ratio_ : 1.0; }
  int samples() const { return static_cast<int>(samples_.size()); }

 private:
  struct Frame {
    Timestamp t = 0;
    int keyframe = -1;
    Vec3 p = Vec3::Zero();
    Mat3 C = Mat3::Zero();
  };
  Options options_;
  double own_fraction_;
  Frame last_[2];
  int have_ = 0;  ///< how many of last_ follow each other
  std::deque<double> samples_;
  double ratio_ = 1.0;
};

}  // namespace vinav

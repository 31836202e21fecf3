// Does the visual odometry's covariance describe its error? NEES of its absolute poses and of its relative motions
// (a fixed time apart) against ground truth, as mean NEES and the share inside the χ²(6) 95 % band.
//
// Absolute: the truth is expressed in the VO world, whose origin is the first good frame (where the VO covariance
// is ~0): T_true = T_gt(t0)⁻¹ T_gt(t); error e = T̂ ⊟ T_true (vinav's [dp; dθ]); NEES = eᵀ Σ⁻¹ e with Σ the
// frame's absolute covariance. Relative: for each good frame i the first good frame j with t_j − t_i ≥ delta;
// e = T̂_i_j ⊟ T_true_i_j, Σ from the keyframe chain (KeyframeChain::relative_covariance), rebuilt from the
// frames' links so that a variance factor can be tried without running the VO again.
#pragma once

#include <vector>

#include "vinav/frontend/visual_odometry.h"
#include "vinav/sensors/types.h"

namespace vinav {

struct NeesStats {
  int samples = 0;
  double mean = 0.0;            ///< mean NEES (6 when consistent)
  double inside_band = 0.0;     ///< fraction of samples inside [χ²(6, 0.025), χ²(6, 0.975)]
  double above_band = 0.0;      ///< fraction above it (over-confident samples)
  double median = 0.0;
};

/// Summary statistics of NEES samples of dimension dof.
NeesStats nees_stats(std::vector<double> nees, int dof = 6);

struct VoConsistency {
  NeesStats absolute, relative;
};

/// One relative-motion sample: frames at t_from and t_to, the error e = T̂ ⊟ T_true of their motion, the covariance
/// it was judged by, its NEES, and the keyframes the two frames were tracked from.
struct RelativeNeesSample {
  Timestamp t_from = 0, t_to = 0;
  Vec6 error = Vec6::Zero();
  Mat6 cov = Mat6::Zero();
  double nees = 0.0;
  int keyframe_from = -1, keyframe_to = -1;
  Pose T_true;  ///< the true relative motion T_from_to
};

/// NEES of the good frames' absolute poses and of their relative motions delta_s apart against groundtruth
/// (T_w_c, interpolated at the frame stamps; frames without truth within max_gap_s are skipped). scale multiplies
/// every frame-to-keyframe covariance (1 = as the VO gave it). With keyframes_exact the covariances are the ones
/// vinav used before the keyframe chain (for comparison): absolute = the frame-to-keyframe one rotated into the
/// world, the keyframe's pose taken as exact; relative = that absolute covariance expressed in the earlier frame.
/// relative_samples, when given, receives every relative sample (for error-source studies). keyframe_shared_fraction
/// is the chain's (KeyframeChain), the VO's default unless a study tries another.
VoConsistency vo_consistency(const std::vector<VoFrameResult>& frames, const std::vector<StampedPose>& groundtruth,
                             double delta_s = 1.0, double scale = 1.0, double max_gap_s = 0.05,
                             bool keyframes_exact = false,
                             std::vector<RelativeNeesSample>* relative_samples = nullptr,
                             double keyframe_shared_fraction = VoOptions{}.keyframe_shared_fraction);

}  // namespace vinav

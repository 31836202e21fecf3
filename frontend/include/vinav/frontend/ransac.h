// RANSAC over 3-point samples for the rigid camera motion between two sets of back-projected RGB-D points.
//
// Model: x_ref = T_ref_cur · x_cur. Each pair i carries an isotropic 1-σ σ_i (m, e.g. from point_sigma() of both
// ends), so the inlier test |x_ref − T·x_cur| < max(inlier_sigmas · σ_i, min_threshold_m) grows with depth as the
// Kinect noise does. The iteration count adapts to the inlier ratio seen so far (N = log(1−p) / log(1−w³)).
// The best hypothesis is refit on all its inliers with the chosen absolute-orientation method, inliers are
// re-selected and refit again, and the covariance of [dp; dθ] comes from the final inlier residuals.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vinav/frontend/absolute_orientation.h"
#include "vinav/sensors/geometry.h"
#include "vinav/sensors/types.h"

namespace vinav {

struct RansacOptions {
  double confidence = 0.999;     ///< probability of drawing one all-inlier sample
  int min_iterations = 20;       ///< even when the first samples look perfect
  int max_iterations = 2000;     ///< hard cap on samples
  double inlier_sigmas = 3.0;    ///< inlier if the residual is below this many σ_i ...
  double min_threshold_m = 0.004;///< ... or below this floor (m)
  int min_matches = 6;           ///< fewer pairs: TooFewMatches
  int min_inliers = 10;          ///< fewer inliers: TooFewInliers
  double min_sample_spread = 0.02;  ///< m; a sample whose triangle is thinner (2·area / longest side) is skipped
  int refit_rounds = 2;          ///< refit on inliers, re-select, refit ...
  AbsoluteOrientationOptions refit;  ///< the refit's method (ClosedForm default; PaperAdjustment selectable)
  std::uint64_t seed = 42;       ///< fixed seed: runs repeat exactly
  bool IsValid(std::string* error) const;
};

struct RansacResult {
  /// T_ref_cur, cov of [dp; dθ], matches = pairs given, inliers; status/reason when not Ok. Stamps left 0.
  PoseMeasurement measurement;
  Pose T_ref_cur;
  std::vector<char> inlier;      ///< per pair
  int iterations = 0;
  double rmse_m = 0.0;           ///< RMS residual over the inliers
};

/// Never throws on bad data: non-finite pairs are ignored, and every failure is a status with a reason.
RansacResult ransac_rigid_motion(const std::vector<Vec3>& x_ref, const std::vector<Vec3>& x_cur,
                                 const std::vector<double>& sigma, const RansacOptions& options = {});

}  // namespace vinav

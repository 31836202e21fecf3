// Descriptor matching: brute-force kNN with Lowe's ratio test and an optional mutual check.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "vinav/frontend/features.h"

namespace vinav {

struct MatchOptions {
  double ratio = 0.8;        ///< Lowe's ratio (best / second best distance); 1 disables it
  bool mutual_check = false; ///< keep a match only if it is also the best in the other direction
};

/// Matches query -> train; queryIdx indexes a, trainIdx indexes b. Works for L2 and Hamming (a.norm_type).
std::vector<cv::DMatch> match_features(const FeatureSet& a, const FeatureSet& b, const MatchOptions& options = {});

}  // namespace vinav

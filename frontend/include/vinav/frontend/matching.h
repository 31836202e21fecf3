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

/// Distance between descriptor row ia of a and row ib of b under a.norm_type: L2 for CV_32F and CV_8U rows
/// (quantised descriptors), Hamming for binary ones; the same figure cv::BFMatcher reports.
double descriptor_distance(const FeatureSet& a, int ia, const FeatureSet& b, int ib);

/// Matches query -> train; queryIdx indexes a, trainIdx indexes b. Works for L2 (CV_32F or CV_8U rows) and Hamming
/// (a.norm_type).
std::vector<cv::DMatch> match_features(const FeatureSet& a, const FeatureSet& b, const MatchOptions& options = {});

}  // namespace vinav

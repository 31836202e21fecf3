// Brute-force kNN matching with ratio test and optional mutual check.
#include "vinav/frontend/matching.h"

#include <opencv2/features2d.hpp>

namespace vinav {

std::vector<cv::DMatch> match_features(const FeatureSet& a, const FeatureSet& b, const MatchOptions& options) {
  std::vector<cv::DMatch> out;
  if (a.descriptors.empty() || b.descriptors.empty()) return out;
  cv::BFMatcher matcher(a.norm_type, false);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(a.descriptors, b.descriptors, knn, 2);
  std::vector<int> best_in_a;
  if (options.mutual_check) {
    std::vector<cv::DMatch> reverse;
    matcher.match(b.descriptors, a.descriptors, reverse);
    best_in_a.assign(b.descriptors.rows, -1);
    for (const auto& m : reverse) best_in_a[m.queryIdx] = m.trainIdx;
  }
  for (const auto& k : knn) {
    if (k.empty()) continue;
    if (k.size() >= 2 && options.ratio < 1.0 && !(k[0].distance < options.ratio * k[1].distance)) continue;
    if (options.mutual_check && best_in_a[k[0].trainIdx] != k[0].queryIdx) continue;
    out.push_back(k[0]);
  }
  return out;
}

}  // namespace vinav

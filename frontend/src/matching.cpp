// Brute-force kNN matching with ratio test and optional mutual check; one descriptor distance for guided matching.
#include "vinav/frontend/matching.h"

#include <cmath>
#include <cstdint>
#include <opencv2/core/hal/hal.hpp>
#include <opencv2/features2d.hpp>

namespace vinav {

double descriptor_distance(const FeatureSet& a, int ia, const FeatureSet& b, int ib) {
  const int n = a.descriptors.cols;
  if (a.norm_type == cv::NORM_HAMMING)
    return cv::hal::normHamming(a.descriptors.ptr<std::uint8_t>(ia), b.descriptors.ptr<std::uint8_t>(ib), n);
  if (a.descriptors.depth() == CV_8U) {
    // Integer sum of squares: exact, and a loop the compiler vectorises (a float sum it may not reorder).
    const std::uint8_t* pa = a.descriptors.ptr<std::uint8_t>(ia);
    const std::uint8_t* pb = b.descriptors.ptr<std::uint8_t>(ib);
    int s = 0;
    for (int k = 0; k < n; ++k) {
      const int d = static_cast<int>(pa[k]) - pb[k];
      s += d * d;
    }
    return std::sqrt(static_cast<double>(s));
  }
  return std::sqrt(static_cast<double>(cv::hal::normL2Sqr_(a.descriptors.ptr<float>(ia), b.descriptors.ptr<float>(ib), n)));
}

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

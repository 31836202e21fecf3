// Features and matches on two frames with the time of every stage (the paper's Tables 1/2 quantities).
#include "vinav/eval/report/match_pair.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "vinav/frontend/camera_geometry.h"
#include "vinav/frontend/feature_factory.h"
#include "vinav/frontend/matching.h"
#include "vinav/sensors/time.h"

namespace vinav {

MatchPairResult match_image_pair(const MatchPairOptions& o, const cv::Mat& im1, const cv::Mat& im2, const cv::Mat& d1,
                                 const cv::Mat& d2, const CameraModel& cam) {
  FeatureOptions fo;
  fo.method = o.method;
  fo.preprocessing = o.preprocessing;
  if (o.max_features > 0) {
    fo.detector.max_keypoints = o.max_features;
    fo.opencv.max_features = o.max_features;
  }
  std::string why;
  if (!fo.IsValid(&why)) throw std::invalid_argument(why);
  if (!(o.ratio > 0 && o.ratio <= 1)) throw std::invalid_argument("the ratio must be in (0, 1]");
  const auto ex = make_feature_extractor(fo);
  MatchPairResult c;
  c.name = ex->name();
  c.a = ex->extract(im1);
  c.b = ex->extract(im2);
  MatchOptions mo;
  mo.ratio = o.ratio;
  mo.mutual_check = o.mutual;
  auto t0 = std::chrono::steady_clock::now();
  c.matches = match_features(c.a, c.b, mo);
  c.ms_match = ms_since(t0);
  if (!d1.empty() && !d2.empty()) {
    t0 = std::chrono::steady_clock::now();
    const auto g1 = compute_keypoint_geometry(c.a.keypoints, d1, cam);
    const auto g2 = compute_keypoint_geometry(c.b.keypoints, d2, cam);
    std::vector<Vec3> x1, x2;
    std::vector<double> sigma;
    std::vector<int> idx;
    for (size_t i = 0; i < c.matches.size(); ++i) {
      const auto& p = g1[c.matches[i].queryIdx];
      const auto& q = g2[c.matches[i].trainIdx];
      if (!p.has_depth || !q.has_depth) continue;
      x1.push_back(p.x_c);
      x2.push_back(q.x_c);
      sigma.push_back(std::sqrt(p.sigma_z * p.sigma_z + q.sigma_z * q.sigma_z));
      idx.push_back(static_cast<int>(i));
    }
    c.with_depth = static_cast<int>(x1.size());
    c.ransac = ransac_rigid_motion(x1, x2, sigma);  // T_1_2: x1 = T·x2
    // Expand the per-pair inlier flags to per-match flags (matches without depth are not inliers).
    std::vector<char> per_match(c.matches.size(), 0);
    for (size_t j = 0; j < idx.size() && j < c.ransac.inlier.size(); ++j) per_match[idx[j]] = c.ransac.inlier[j];
    c.ransac.inlier = per_match;
    c.ms_ransac = ms_since(t0);
    c.has_ransac = true;
  }
  return c;
}

}  // namespace vinav

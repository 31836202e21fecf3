// Features and matches on two frames, the quantities of the paper's Tables 1/2: feature points per image, ratio-test
// matches, matches with depth and the RANSAC inliers of the rigid motion, with the time of every stage.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vinav/frontend/features.h"
#include "vinav/frontend/ransac.h"
#include "vinav/sensors/camera.h"

namespace vinav {

struct MatchPairOptions {
  std::string method = "default";      ///< a feature_factory method: default | paper | radial | sift | orb
  std::string preprocessing = "auto";  ///< auto | grey | E | H | C_lambda (vinav's extractors)
  int max_features = 0;                ///< 0 = the method's default cap
  double ratio = 0.8;                  ///< Lowe's ratio test
  bool mutual = false;                 ///< keep only mutual best matches
};

struct MatchPairResult {
  std::string name;                    ///< the extractor's name
  FeatureSet a, b;                     ///< features of both images (with detect / describe times)
  std::vector<cv::DMatch> matches;     ///< query in a, train in b
  double ms_match = 0, ms_ransac = 0;
  bool has_ransac = false;             ///< both depth images given
  RansacResult ransac;                 ///< inlier flags per match (matches without depth are not inliers)
  int with_depth = 0;                  ///< matches with depth in both frames
  double ms_total() const { return a.ms_detect + b.ms_detect + a.ms_describe + b.ms_describe + ms_match + ms_ransac; }
};

/// Extracts, matches and (with both depths, CV_32F metres) runs RANSAC on the pair. Throws std::invalid_argument for
/// invalid options.
MatchPairResult match_image_pair(const MatchPairOptions& options, const cv::Mat& im1, const cv::Mat& im2,
                                 const cv::Mat& depth1, const cv::Mat& depth2, const CameraModel& camera);

}  // namespace vinav

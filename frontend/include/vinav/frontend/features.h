// Feature extraction behind one interface: vinav's improved SIFT variants and OpenCV's SIFT/ORB.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vinav {

/// Keypoints (pixel coordinates in the distorted input image) and one descriptor row each.
struct FeatureSet {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;            ///< CV_32F (L2) or CV_8U (Hamming), one row per keypoint
  int norm_type = cv::NORM_L2;    ///< cv::NORM_L2 or cv::NORM_HAMMING
  double ms_detect = 0.0, ms_describe = 0.0;  ///< time per stage
};

/// Detects and describes features on a BGR (CV_8UC3) or grey (CV_8UC1) image.
/// A blank or constant image gives an empty set, never an error.
class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  virtual FeatureSet extract(const cv::Mat& image) const = 0;
  virtual std::string name() const = 0;
};

/// Options of the OpenCV-backed extractors (the classic path, for comparison).
struct OpenCvFeatureOptions {
  int max_features = 0;          ///< 0 = unlimited for SIFT; ORB uses 2000 when 0
  double sift_contrast_threshold = 0.04;
  double sift_edge_threshold = 10.0;
};

/// cv::SIFT (128-D, L2) and cv::ORB (256-bit, Hamming).
std::unique_ptr<FeatureExtractor> make_opencv_sift(const OpenCvFeatureOptions& options = {});
std::unique_ptr<FeatureExtractor> make_opencv_orb(const OpenCvFeatureOptions& options = {});

}  // namespace vinav

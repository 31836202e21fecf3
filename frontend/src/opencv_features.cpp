// The classic path: cv::SIFT and cv::ORB behind vinav's FeatureExtractor interface.
#include <chrono>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "vinav/frontend/features.h"
#include "vinav/sensors/time.h"

namespace vinav {
namespace {

cv::Mat to_grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

class OpenCvExtractor final : public FeatureExtractor {
 public:
  OpenCvExtractor(cv::Ptr<cv::Feature2D> impl, std::string name, int norm)
      : impl_(std::move(impl)), name_(std::move(name)), norm_(norm) {}

  FeatureSet extract(const cv::Mat& image) const override {
    FeatureSet out;
    out.norm_type = norm_;
    if (image.empty()) return out;
    const cv::Mat grey = to_grey(image);
    auto t0 = std::chrono::steady_clock::now();
    impl_->detect(grey, out.keypoints);
    out.ms_detect = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    if (!out.keypoints.empty()) impl_->compute(grey, out.keypoints, out.descriptors);
    out.ms_describe = ms_since(t0);
    return out;
  }
  std::string name() const override { return name_; }

 private:
  cv::Ptr<cv::Feature2D> impl_;
  std::string name_;
  int norm_;
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_opencv_sift(const OpenCvFeatureOptions& o) {
  return std::make_unique<OpenCvExtractor>(
      cv::SIFT::create(o.max_features, 3, o.sift_contrast_threshold, o.sift_edge_threshold), "sift", cv::NORM_L2);
}

std::unique_ptr<FeatureExtractor> make_opencv_orb(const OpenCvFeatureOptions& o) {
  return std::make_unique<OpenCvExtractor>(cv::ORB::create(o.max_features > 0 ? o.max_features : 2000), "orb",
                                           cv::NORM_HAMMING);
}

}  // namespace vinav

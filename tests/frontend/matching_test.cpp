// The default extractor + matching against rotated copies of a real frame (known homography), and match_features.
#include "vinav/frontend/matching.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "test_utils.h"
#include "vinav/frontend/feature_factory.h"

namespace vinav {
namespace {

struct Outcome {
  int matches = 0, correct = 0;
};

Outcome match_rotated(const FeatureExtractor& ex, const cv::Mat& bgr, double deg) {
  const cv::Mat A = cv::getRotationMatrix2D(cv::Point2f((bgr.cols - 1) * 0.5f, (bgr.rows - 1) * 0.5f), deg, 1.0);
  cv::Mat rot;
  cv::warpAffine(bgr, rot, A, bgr.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  const FeatureSet a = ex.extract(bgr), b = ex.extract(rot);
  const auto m = match_features(a, b);
  Outcome o;
  o.matches = static_cast<int>(m.size());
  for (const auto& d : m) {
    const cv::Point2f p = a.keypoints[d.queryIdx].pt, q = b.keypoints[d.trainIdx].pt;
    const double x = A.at<double>(0, 0) * p.x + A.at<double>(0, 1) * p.y + A.at<double>(0, 2);
    const double y = A.at<double>(1, 0) * p.x + A.at<double>(1, 1) * p.y + A.at<double>(1, 2);
    if (std::hypot(x - q.x, y - q.y) < 3.0) ++o.correct;
  }
  return o;
}

TEST(Matching, DefaultDescriptorMatchesRotatedCopies) {
  const cv::Mat bgr = cv::imread(test::data_path("tum_fr1_xyz_20/rgb/1305031102.211214.png").string());
  ASSERT_FALSE(bgr.empty());
  const auto ex = make_feature_extractor(FeatureOptions{});
  for (double deg : {30.0, 60.0, 90.0}) {
    const Outcome o = match_rotated(*ex, bgr, deg);
    EXPECT_GT(o.correct, 300) << deg << "°";
    EXPECT_GE(o.correct, 0.9 * o.matches) << deg << "°: " << o.correct << " of " << o.matches;
  }
}

TEST(Matching, PaperPresetLosesAt30DegreesButNotAt90) {
  const cv::Mat bgr = cv::imread(test::data_path("tum_fr1_xyz_20/rgb/1305031102.211214.png").string());
  FeatureOptions o;
  o.method = "paper";
  o.preprocessing = "grey";
  const auto ex = make_feature_extractor(o);
  const Outcome a30 = match_rotated(*ex, bgr, 30), a90 = match_rotated(*ex, bgr, 90);
  EXPECT_GT(a90.correct, 3 * a30.correct);
}

TEST(Matching, RatioAndMutualCheck) {
  FeatureSet a, b;
  a.descriptors = (cv::Mat_<float>(3, 2) << 0, 0, 10, 0, 0, 10);
  b.descriptors = (cv::Mat_<float>(4, 2) << 0.1f, 0, 10, 0.2f, 10, -0.21f, 0, 9.9f);
  // a0 -> b0 clear; a1 -> b1/b2 ambiguous (ratio fails); a2 -> b3 clear.
  auto m = match_features(a, b, MatchOptions{0.8, false});
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].queryIdx, 0);
  EXPECT_EQ(m[0].trainIdx, 0);
  EXPECT_EQ(m[1].trainIdx, 3);
  m = match_features(a, b, MatchOptions{1.0, true});
  EXPECT_EQ(m.size(), 3u);  // a1 -> b1 is mutual (b1's best is a1)
  EXPECT_TRUE(match_features(FeatureSet{}, b).empty());
}

}  // namespace
}  // namespace vinav

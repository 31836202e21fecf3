// DoG detector: blobs of known scale at the right place and scale, no keypoints on blank images, options, caps.
#include "vinav/frontend/dog_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "test_utils.h"

namespace vinav {
namespace {

// Dark Gaussian-profile blobs of standard deviation s on a bright background.
cv::Mat blob_image(int w, int h, const std::vector<cv::Point3f>& blobs) {
  cv::Mat img(h, w, CV_32F, cv::Scalar(0.8f));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (const auto& b : blobs) {
        const float r2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
        img.at<float>(y, x) -= 0.6f * std::exp(-r2 / (2 * b.z * b.z));
      }
  return img;
}

TEST(DogDetector, FindsBlobsAtTheirScale) {
  // A Gaussian blob of std s has its scale-normalised Laplacian extremum at σ = s.
  const std::vector<cv::Point3f> blobs = {{80.3f, 70.6f, 2.5f}, {220.0f, 90.0f, 4.0f}, {120.5f, 200.2f, 7.0f},
                                          {260.7f, 210.4f, 12.0f}};
  const cv::Mat img = blob_image(340, 280, blobs);
  DogDetectorOptions o;
  o.grid_cols = o.grid_rows = 0;
  DogDetector det(o);
  ScaleSpace ss;
  const auto kps = det.detect(img, &ss);
  ASSERT_FALSE(ss.empty());
  for (const auto& b : blobs) {
    const DogKeypoint* best = nullptr;
    for (const auto& k : kps)
      if (std::hypot(k.x - b.x, k.y - b.y) < 0.5 * b.z && (!best || k.response > best->response)) best = &k;
    ASSERT_NE(best, nullptr) << "no keypoint near the blob of σ " << b.z;
    EXPECT_NEAR(best->x, b.x, 0.15 * b.z + 0.3);
    EXPECT_NEAR(best->y, b.y, 0.15 * b.z + 0.3);
    EXPECT_NEAR(best->sigma / b.z, 1.0, 0.2) << "blob σ " << b.z;
    const cv::KeyPoint cvk = to_cv_keypoint(*best);
    EXPECT_FLOAT_EQ(cvk.size, 2 * best->sigma);
    EXPECT_EQ(cvk.angle, -1.0f);
  }
}

TEST(DogDetector, UpsampledPyramidAgreesOnPositionAndScale) {
  const cv::Mat img = blob_image(200, 160, {{90.4f, 70.3f, 3.0f}});
  DogDetectorOptions o;
  o.upsample = true;
  o.sigma = 1.6;
  const auto kps = DogDetector(o).detect(img);
  ASSERT_FALSE(kps.empty());
  const DogKeypoint& k = kps.front();  // strongest
  EXPECT_NEAR(k.x, 90.4, 0.5);
  EXPECT_NEAR(k.y, 70.3, 0.5);
  EXPECT_NEAR(k.sigma / 3.0, 1.0, 0.2);
}

TEST(DogDetector, BlankConstantAndTinyImagesGiveNoKeypoints) {
  DogDetector det;
  EXPECT_TRUE(det.detect(cv::Mat()).empty());
  EXPECT_TRUE(det.detect(cv::Mat(480, 640, CV_32F, cv::Scalar(0))).empty());
  EXPECT_TRUE(det.detect(cv::Mat(480, 640, CV_32F, cv::Scalar(0.37))).empty());
  EXPECT_TRUE(det.detect(cv::Mat(7, 9, CV_32F, cv::Scalar(0.5))).empty());
  EXPECT_THROW(det.detect(cv::Mat(10, 10, CV_8U, cv::Scalar(0))), std::invalid_argument);
}

TEST(DogDetector, CapAndBucketingKeepTheStrongestSpreadOut) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  cv::Mat noise(240, 320, CV_32F);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x) noise.at<float>(y, x) = u(rng);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  DogDetectorOptions o;
  o.max_keypoints = 0;
  const auto all = DogDetector(o).detect(noise);
  ASSERT_GT(all.size(), 200u);
  o.max_keypoints = 100;
  o.grid_cols = o.grid_rows = 0;
  const auto top = DogDetector(o).detect(noise);
  ASSERT_EQ(top.size(), 100u);
  for (size_t i = 0; i < top.size(); ++i) EXPECT_EQ(top[i].response, all[i].response);
  o.grid_cols = 4;
  o.grid_rows = 3;
  const auto bucketed = DogDetector(o).detect(noise);
  ASSERT_EQ(bucketed.size(), 100u);
  std::vector<int> cells(12, 0);
  for (const auto& k : bucketed) cells[std::min(2, int(k.y / 80)) * 4 + std::min(3, int(k.x / 80))]++;
  for (int c : cells) EXPECT_GE(c, 1);
  // Deterministic: same input, same output.
  const auto again = DogDetector(o).detect(noise);
  ASSERT_EQ(again.size(), bucketed.size());
  for (size_t i = 0; i < again.size(); ++i) EXPECT_EQ(again[i].x, bucketed[i].x);
}

TEST(DogDetector, OptionsValidation) {
  using O = DogDetectorOptions;
  test::expect_options_validation<O>({{"layers_per_octave", [](O& o) { o.layers_per_octave = 0; }},
                                      {"grid_rows", [](O& o) { o.grid_cols = 3, o.grid_rows = 0; }},
                                      {"assumed_blur", [](O& o) { o.assumed_blur = o.sigma; }}});
  O o;
  o.assumed_blur = o.sigma;
  EXPECT_THROW(DogDetector{o}, std::invalid_argument);
}

TEST(DogDetector, ScaleSpaceLayout) {
  const cv::Mat img = blob_image(128, 96, {{64, 48, 4}});
  DogDetectorOptions o;
  const ScaleSpace ss = build_scale_space(img, o);
  ASSERT_GE(ss.gaussian.size(), 2u);
  for (size_t oc = 0; oc < ss.gaussian.size(); ++oc) {
    EXPECT_EQ(ss.gaussian[oc].size(), size_t(o.layers_per_octave + 3));
    EXPECT_EQ(ss.dog[oc].size(), size_t(o.layers_per_octave + 2));
    EXPECT_EQ(ss.gaussian[oc][0].cols, 128 >> oc);
    EXPECT_EQ(ss.octave_scale(int(oc)), double(1 << oc));
  }
}

}  // namespace
}  // namespace vinav

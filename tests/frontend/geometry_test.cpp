// Keypoint undistortion, depth sampling and back-projection (paper eq. 1), Kinect σz, keyframe lookup.
#include <gtest/gtest.h>

#include "vinav/frontend/camera_geometry.h"
#include "vinav/frontend/keyframe_map.h"
#include "vinav/frontend/pose_covariance.h"

namespace vinav {
namespace {

CameraModel fr1_distorted() { return tum_fr1_camera("tum_fr1"); }

TEST(CameraGeometry, BackProjectionInvertsProjectionThroughDistortion) {
  const CameraModel cam = fr1_distorted();
  // A point seen at a raw (distorted) pixel near the corner: undistort, back-project, project, distort again.
  cv::Mat depth(480, 640, CV_32F, cv::Scalar(2.0f));
  std::vector<cv::KeyPoint> kps = {cv::KeyPoint(20.3f, 15.7f, 3.f), cv::KeyPoint(320.f, 240.f, 3.f)};
  const auto g = compute_keypoint_geometry(kps, depth, cam);
  ASSERT_EQ(g.size(), 2u);
  for (const auto& k : g) {
    ASSERT_TRUE(k.has_depth);
    EXPECT_DOUBLE_EQ(k.x_c.z(), 2.0);
    const Eigen::Vector2d uv = cam.project(k.x_c);
    EXPECT_LT((uv - k.uv).norm(), 1e-9);
    EXPECT_LT((cam.distort(uv) - k.uv_raw).norm(), 1e-6);
    EXPECT_NEAR(k.sigma_z, 1.425e-3 * 4.0, 1e-15);
  }
  // fr1's distortion moves corner pixels by tens of pixels.
  EXPECT_GT((g[0].uv - g[0].uv_raw).norm(), 10.0);
}

TEST(CameraGeometry, InvalidAndOutOfRangeDepthIsDropped) {
  CameraModel cam = fr1_distorted();
  cv::Mat depth(480, 640, CV_32F, cv::Scalar(0.0f));
  depth.at<float>(100, 100) = 1.5f;
  depth.at<float>(100, 200) = 0.3f;   // below depth_min 0.5
  depth.at<float>(100, 300) = 6.0f;   // above depth_max 4.5
  depth.at<float>(100, 400) = std::numeric_limits<float>::quiet_NaN();
  std::vector<cv::KeyPoint> kps;
  for (int u : {100, 200, 300, 400, 500}) kps.emplace_back(static_cast<float>(u), 100.f, 3.f);
  kps.emplace_back(-3.f, 100.f, 3.f);  // outside the image
  const auto g = compute_keypoint_geometry(kps, depth, cam);
  EXPECT_TRUE(g[0].has_depth);
  for (size_t i = 1; i < g.size(); ++i) EXPECT_FALSE(g[i].has_depth) << i;
  EXPECT_EQ(count_with_depth(g), 1);
  // No depth image at all: nothing has depth, nothing crashes.
  EXPECT_EQ(count_with_depth(compute_keypoint_geometry(kps, cv::Mat(), cam)), 0);
}

TEST(CameraGeometry, BilinearSamplingInterpolatesButNotAcrossEdges) {
  const CameraModel cam = fr1_distorted();
  cv::Mat depth(480, 640, CV_32F, cv::Scalar(2.0f));
  depth.at<float>(50, 51) = 2.02f;
  DepthSamplingOptions o;
  o.bilinear = true;
  const auto z = sample_depth(depth, Eigen::Vector2d(50.5, 50.0), cam, o);
  ASSERT_TRUE(z.has_value());
  EXPECT_NEAR(*z, 2.01, 1e-6);
  depth.at<float>(50, 51) = 3.0f;  // a depth edge: no interpolation across it
  EXPECT_FALSE(sample_depth(depth, Eigen::Vector2d(50.5, 50.0), cam, o).has_value());
  o.bilinear = false;
  EXPECT_NEAR(*sample_depth(depth, Eigen::Vector2d(50.4, 50.0), cam, o), 2.0, 1e-7);
  o.max_relative_jump = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(CameraGeometry, PointSigmaGrowsWithDepthSquared) {
  const CameraModel cam = fr1_distorted();
  const double s1 = point_sigma(Vec3(0, 0, 1), cam, 1.0), s3 = point_sigma(Vec3(0, 0, 3), cam, 1.0);
  EXPECT_GT(s1, cam.depth_sigma(1.0));
  // σz grows with z² (×9 from 1 to 3 m), the lateral term with z (×3): the sum grows in between.
  EXPECT_GT(s3 / s1, 4.0);
  EXPECT_LT(s3 / s1, 9.0);
}

TEST(KeyframeMap, NearestInPoseNotNewest) {
  KeyframeMap map;
  std::vector<KeypointGeometry> g(1);
  g[0].has_depth = true;
  g[0].x_c = Vec3(0, 0, 2);
  map.add(0, Pose(Quat::Identity(), Vec3(0, 0, 0)), FeatureSet{}, g, 0.5);
  map.add(1, Pose(Quat::Identity(), Vec3(1, 0, 0)), FeatureSet{}, g, 0.5);
  map.add(2, Pose(Quat::Identity(), Vec3(2, 0, 0)), FeatureSet{}, g, 0.5);
  const auto n = map.nearest(Pose(Quat::Identity(), Vec3(0.1, 0, 0)), 2, 0.5);
  ASSERT_EQ(n.size(), 2u);
  EXPECT_EQ(map[n[0]].id, 0);
  EXPECT_EQ(map[n[1]].id, 1);
  EXPECT_EQ(map[2].x_w[0], Vec3(2, 0, 2));
  EXPECT_EQ(map[2].points_with_depth, 1);
  // Bounded map: the keyframe farthest from the newest is forgotten.
  KeyframeMap small(2);
  small.add(0, Pose(Quat::Identity(), Vec3(0, 0, 0)), FeatureSet{}, g, 0.5);
  small.add(1, Pose(Quat::Identity(), Vec3(5, 0, 0)), FeatureSet{}, g, 0.5);
  small.add(2, Pose(Quat::Identity(), Vec3(0.2, 0, 0)), FeatureSet{}, g, 0.5);
  ASSERT_EQ(small.size(), 2);
  EXPECT_EQ(small[0].id, 0);
  EXPECT_EQ(small[1].id, 2);
}

TEST(PoseCovariance, FrameChangeRotatesOnlyThePositionBlock) {
  Mat6 cov = Mat6::Identity();
  cov(0, 0) = 4.0;
  const Pose T(so3_exp(Vec3(0, 0, M_PI / 2)), Vec3(1, 2, 3));
  const Mat6 c = covariance_in_frame(cov, T);
  EXPECT_NEAR(c(1, 1), 4.0, 1e-12);  // x in world is y in the rotated frame
  EXPECT_NEAR(c(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(c(5, 5), 1.0, 1e-12);
  EXPECT_FALSE(invert_information(Mat6::Zero()).has_value());
}

}  // namespace
}  // namespace vinav

// Colour and depth taken at different instants: compute_keypoint_geometry with the camera's motion between them puts
// each keypoint's point where it was at the colour instant (synthetic slanted plane, known answer).
#include <gtest/gtest.h>

#include "vinav/frontend/camera_geometry.h"

namespace vinav {
namespace {

/// A plane n·x = d in the colour-instant camera frame (a desk seen obliquely: depth grows by 0.6 m across the image).
struct SlantedPlane {
  Eigen::Vector3d n = Eigen::Vector3d(0.0, -0.45, 1.0).normalized();
  double d = 1.4;
  /// Where the ray from origin o along r meets the plane.
  Eigen::Vector3d hit(const Eigen::Vector3d& o, const Eigen::Vector3d& r) const { return o + r * ((d - n.dot(o)) / n.dot(r)); }
};

/// The depth image (metres, registered to the colour camera's pixels) a camera at T_rgb_cam sees of the plane.
cv::Mat render_plane_depth(const CameraModel& cam, const SlantedPlane& plane, const Pose& T_rgb_cam) {
  cv::Mat depth(480, 640, CV_32F);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d ray = cam.backproject(cam.undistort(Eigen::Vector2d(u, v)), 1.0);
      const Eigen::Vector3d x_rgb = plane.hit(T_rgb_cam.p, T_rgb_cam.q * ray);
      depth.at<float>(v, u) = static_cast<float>((T_rgb_cam.inverse() * x_rgb).z());
    }
  return depth;
}

TEST(DepthInstant, PointsMoveToTheColourInstant) {
  const CameraModel cam = tum_fr1_camera("tum_fr1");
  const SlantedPlane plane;
  // 10 ms of a fast hand-held motion: 0.5 m/s, 40 deg/s (the depth image is taken 10 ms before the colour image).
  const Pose T_rgb_depth(so3_exp(Eigen::Vector3d(0.3, -0.5, 0.2).normalized() * (-0.010 * 40 * M_PI / 180)),
                         Eigen::Vector3d(0.3, 0.2, 0.4).normalized() * (-0.010 * 0.5));
  const cv::Mat depth = render_plane_depth(cam, plane, T_rgb_depth);
  // Keypoints: plane points seen by the colour camera at its own instant (identity pose), across the image.
  std::vector<cv::KeyPoint> kps;
  std::vector<Eigen::Vector3d> truth;
  for (double u = 60; u < 600; u += 90)
    for (double v = 50; v < 440; v += 70) {
      const Eigen::Vector3d x = plane.hit(Eigen::Vector3d::Zero(), cam.backproject(Eigen::Vector2d(u, v), 1.0));
      const Eigen::Vector2d raw = cam.distort(cam.project(x));
      kps.emplace_back(static_cast<float>(raw.x()), static_cast<float>(raw.y()), 3.f);
      // The truth for the keypoint as stored (float pixel): its ray's hit at the colour instant.
      const Eigen::Vector2d uv = cam.undistort(Eigen::Vector2d(kps.back().pt.x, kps.back().pt.y));
      truth.push_back(plane.hit(Eigen::Vector3d::Zero(), cam.backproject(uv, 1.0)));
    }
  DepthSamplingOptions bilinear;
  bilinear.bilinear = true;
  const auto moved = compute_keypoint_geometry(kps, depth, cam, bilinear, T_rgb_depth);
  const auto unmoved = compute_keypoint_geometry(kps, depth, cam, bilinear);
  ASSERT_EQ(moved.size(), truth.size());
  double worst_moved = 0, worst_unmoved = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    ASSERT_TRUE(moved[i].has_depth && unmoved[i].has_depth) << i;
    worst_moved = std::max(worst_moved, (moved[i].x_c - truth[i]).norm());
    worst_unmoved = std::max(worst_unmoved, (unmoved[i].x_c - truth[i]).norm());
    // Still on the keypoint's ray: it projects where the keypoint was seen.
    EXPECT_LT((cam.project(moved[i].x_c) - moved[i].uv).norm(), 1e-6);
  }
  EXPECT_GT(worst_unmoved, 4e-3) << "the motion must matter in this case";
  EXPECT_LT(worst_moved, 0.3e-3) << "unmoved worst " << worst_unmoved;
}

TEST(DepthInstant, NoMotionChangesNothing) {
  const CameraModel cam = tum_fr1_camera("tum_fr1");
  const cv::Mat depth = render_plane_depth(cam, SlantedPlane{}, Pose());
  std::vector<cv::KeyPoint> kps = {cv::KeyPoint(100.4f, 200.7f, 3.f), cv::KeyPoint(500.f, 60.2f, 3.f)};
  const auto a = compute_keypoint_geometry(kps, depth, cam, {}, Pose());
  const auto b = compute_keypoint_geometry(kps, depth, cam);
  for (size_t i = 0; i < kps.size(); ++i) {
    ASSERT_TRUE(a[i].has_depth);
    EXPECT_LT((a[i].x_c - b[i].x_c).norm(), 1e-12);
  }
}

TEST(DepthInstant, PointMovedOffTheDepthImageHasNoDepth) {
  const CameraModel cam = tum_fr1_camera("tum_fr1");
  // The depth camera 8 cm to the right: a keypoint at the left edge was outside the depth image then.
  const Pose T_rgb_depth(Quat::Identity(), Eigen::Vector3d(0.08, 0, 0));
  const cv::Mat depth = render_plane_depth(cam, SlantedPlane{}, T_rgb_depth);
  std::vector<cv::KeyPoint> kps = {cv::KeyPoint(2.f, 240.f, 3.f), cv::KeyPoint(320.f, 240.f, 3.f)};
  const auto g = compute_keypoint_geometry(kps, depth, cam, {}, T_rgb_depth);
  EXPECT_FALSE(g[0].has_depth);
  EXPECT_TRUE(g[1].has_depth);
}

}  // namespace
}  // namespace vinav

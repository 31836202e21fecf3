// undistorted_pixel_rays: each raw pixel's ray, the inverse of projecting and distorting a point on it.
#include <gtest/gtest.h>

#include "vinav/sensors/pixel_rays.h"

namespace vinav {
namespace {

TEST(PixelRays, EachRayProjectsBackOntoItsRawPixel) {
  const CameraModel camera = tum_fr1_camera("test");  // with the Freiburg 1 distortion
  const std::vector<Eigen::Vector2d> rays = undistorted_pixel_rays(camera);
  ASSERT_EQ(rays.size(), static_cast<size_t>(camera.width * camera.height));
  for (int v = 0; v < camera.height; v += 29)
    for (int u = 0; u < camera.width; u += 31) {
      const Eigen::Vector2d& r = rays[static_cast<size_t>(v) * camera.width + u];
      const Eigen::Vector2d raw = camera.distort(camera.project(Eigen::Vector3d(r.x() * 2.0, r.y() * 2.0, 2.0)));
      EXPECT_LT((raw - Eigen::Vector2d(u, v)).norm(), 1e-3) << u << "," << v;
    }
  CameraModel pinhole;
  const std::vector<Eigen::Vector2d> ideal = undistorted_pixel_rays(pinhole);
  const Eigen::Vector2d& r = ideal[static_cast<size_t>(100) * pinhole.width + 400];
  EXPECT_NEAR(r.x(), (400 - pinhole.cx) / pinhole.fx, 1e-12);
  EXPECT_NEAR(r.y(), (100 - pinhole.cy) / pinhole.fy, 1e-12);
}

}  // namespace
}  // namespace vinav

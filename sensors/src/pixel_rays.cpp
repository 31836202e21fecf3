// The undistorted ray of every raw pixel.
#include "vinav/sensors/pixel_rays.h"

namespace vinav {

std::vector<Eigen::Vector2d> undistorted_pixel_rays(const CameraModel& camera) {
  std::vector<Eigen::Vector2d> rays(static_cast<size_t>(camera.width) * camera.height);
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector2d und = camera.undistort(Eigen::Vector2d(u, v));
      rays[static_cast<size_t>(v) * camera.width + u] =
          Eigen::Vector2d((und.x() - camera.cx) / camera.fx, (und.y() - camera.cy) / camera.fy);
    }
  return rays;
}

}  // namespace vinav

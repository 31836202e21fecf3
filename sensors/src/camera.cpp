// CameraModel: Brown-Conrady distortion and its iterative inverse; the built-in TUM fr1 intrinsics.
#include "vinav/sensors/camera.h"

#include <cmath>

namespace vinav {

CameraModel tum_fr1_camera(const std::string& name) {
  CameraModel c;
  c.name = name;
  c.fx = 517.306408;
  c.fy = 516.469215;
  c.cx = 318.643040;
  c.cy = 255.313989;
  c.distortion = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};
  return c;
}

bool CameraModel::has_distortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& uv) const {
  const double x = (uv.x() - cx) / fx, y = (uv.y() - cy) / fy;
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3], k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& uv) const {
  if (!has_distortion()) return uv;
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3], k3 = distortion[4];
  const double xd = (uv.x() - cx) / fx, yd = (uv.y() - cy) / fy;
  double x = xd, y = yd;
  for (int it = 0; it < 30; ++it) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    const double xn = (xd - dx) / radial, yn = (yd - dy) / radial;
    const bool done = std::abs(xn - x) + std::abs(yn - y) < 1e-12;
    x = xn;
    y = yn;
    if (done) break;
  }
  return {fx * x + cx, fy * y + cy};
}

bool CameraModel::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (width <= 0 || height <= 0) return fail("width and height must be positive");
  if (!(fx > 0 && fy > 0)) return fail("fx and fy must be positive");
  if (!(cx >= 0 && cx < width && cy >= 0 && cy < height)) return fail("cx, cy must lie inside the image");
  if (!(depth_scale > 0)) return fail("depth_scale must be positive");
  if (!(depth_min >= 0 && depth_max > depth_min)) return fail("need 0 <= depth_min < depth_max");
  for (double d : distortion)
    if (!std::isfinite(d)) return fail("distortion coefficients must be finite");
  return true;
}

}  // namespace vinav

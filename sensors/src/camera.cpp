// CameraModel: Brown-Conrady distortion and its iterative inverse; the built-in TUM fr1 intrinsics.
#include "vinav/sensors/camera.h"

#include <cmath>

#include "vinav/sensors/field_check.h"

namespace vinav {

CameraModel tum_fr1_camera(const std::string& name) {
  CameraModel c;
  c.name = name;
  c.fx = 517.306408;
  c.fy = 516.469215;
  c.cx = 318.643040;
  c.cy = 255.313989;
  c.distortion = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};
  c.frame_disparity_sigma = {7.6e-3, 6.5e-3, 14.9e-3};  // measured on fr1_xyz's depth (config/cameras/tum_fr1.yaml)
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
  // The one place of the camera's ranges: the config loader reports a broken one at its key's line.
  bool finite_distortion = true;
  for (double d : distortion) finite_distortion = finite_distortion && std::isfinite(d);
  bool disparity_sigma_ok = true;
  for (double s : frame_disparity_sigma) disparity_sigma_ok = disparity_sigma_ok && std::isfinite(s) && s >= 0;
  return FieldCheck(error)
      .integer("width", width, 1, 100000)
      .integer("height", height, 1, 100000)
      .number("fx", fx, Bounds::positive())
      .number("fy", fy, Bounds::positive())
      .number("cx", cx, Bounds::closed_open(0.0, width), "inside the image")
      .number("cy", cy, Bounds::closed_open(0.0, height), "inside the image")
      .rule("distortion", finite_distortion, "expected finite coefficients")
      .number("depth_scale", depth_scale, Bounds::positive())
      .number("depth_min", depth_min, Bounds::non_negative())
      .number("depth_max", depth_max, Bounds::greater_than(depth_min), "above depth_min")
      .number("depth_sigma_coeff", depth_sigma_coeff, Bounds::non_negative())
      .rule("frame_disparity_sigma", disparity_sigma_ok, "expected three finite values >= 0")
      .ok();
}

}  // namespace vinav

// Depth sampling, undistortion and back-projection of keypoints.
#include "vinav/frontend/camera_geometry.h"

#include <cmath>

#include "vinav/sensors/field_check.h"

namespace vinav {

bool DepthSamplingOptions::IsValid(std::string* error) const {
  return FieldCheck(error).number("max_relative_jump", max_relative_jump, Bounds::open(0.0, 1.0)).ok();
}

namespace {
bool valid_z(float z, const CameraModel& camera) {
  return std::isfinite(z) && z > 0.0f && z >= camera.depth_min && z <= camera.depth_max;
}
}  // namespace

std::optional<double> sample_depth(const cv::Mat& depth_m, const Eigen::Vector2d& uv_raw, const CameraModel& camera,
                                   const DepthSamplingOptions& options) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) return std::nullopt;
  if (!std::isfinite(uv_raw.x()) || !std::isfinite(uv_raw.y())) return std::nullopt;
  if (!options.bilinear) {
    const int u = static_cast<int>(std::lround(uv_raw.x())), v = static_cast<int>(std::lround(uv_raw.y()));
    if (u < 0 || v < 0 || u >= depth_m.cols || v >= depth_m.rows) return std::nullopt;
    const float z = depth_m.at<float>(v, u);
    if (!valid_z(z, camera)) return std::nullopt;
    return static_cast<double>(z);
  }
  const int u0 = static_cast<int>(std::floor(uv_raw.x())), v0 = static_cast<int>(std::floor(uv_raw.y()));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= depth_m.cols || v0 + 1 >= depth_m.rows) return std::nullopt;
  const float z00 = depth_m.at<float>(v0, u0), z01 = depth_m.at<float>(v0, u0 + 1);
  const float z10 = depth_m.at<float>(v0 + 1, u0), z11 = depth_m.at<float>(v0 + 1, u0 + 1);
  for (float z : {z00, z01, z10, z11})
    if (!valid_z(z, camera)) return std::nullopt;
  const float zmin = std::min(std::min(z00, z01), std::min(z10, z11));
  const float zmax = std::max(std::max(z00, z01), std::max(z10, z11));
  if (zmax - zmin > options.max_relative_jump * zmin) return std::nullopt;
  const double a = uv_raw.x() - u0, b = uv_raw.y() - v0;
  return (1 - b) * ((1 - a) * z00 + a * z01) + b * ((1 - a) * z10 + a * z11);
}

std::vector<KeypointGeometry> compute_keypoint_geometry(const std::vector<cv::KeyPoint>& keypoints,
                                                        const cv::Mat& depth_m, const CameraModel& camera,
                                                        const DepthSamplingOptions& options,
                                                        const std::optional<Pose>& T_rgb_depth) {
  std::vector<KeypointGeometry> out(keypoints.size());
  // The colour-instant camera in the depth-instant camera.
  const std::optional<Pose> T_depth_rgb = T_rgb_depth ? std::optional<Pose>(T_rgb_depth->inverse()) : std::nullopt;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    KeypointGeometry& g = out[i];
    g.uv_raw = Eigen::Vector2d(keypoints[i].pt.x, keypoints[i].pt.y);
    g.uv = camera.undistort(g.uv_raw);
    if (!std::isfinite(g.uv.x()) || !std::isfinite(g.uv.y())) {
      g.uv = g.uv_raw;  // undistortion diverged (far outside the calibrated field): keep it, but give it no depth
      continue;
    }
    std::optional<double> z = sample_depth(depth_m, g.uv_raw, camera, options);
    if (!z) continue;
    Eigen::Vector3d x_c = camera.backproject(g.uv, *z);
    if (T_depth_rgb) {
      // The point stays on the keypoint's ray (where the colour image saw it); only its distance comes from the depth
      // image, read at the pixel the point had at the depth instant. λ = depth along the ray at the colour instant
      // such that the point's depth at the depth instant is the depth read there; two rounds (the first reads at a
      // pixel found from the unmoved depth).
      const Eigen::Vector3d ray = camera.backproject(g.uv, 1.0);
      const Eigen::Vector3d ray_d = T_depth_rgb->q * ray;
      const Eigen::Vector3d& origin_d = T_depth_rgb->p;
      double lambda = *z;
      for (int round = 0; round < 2 && z; ++round) {
        const Eigen::Vector3d x_d = lambda * ray_d + origin_d;
        z = x_d.z() > 0 && ray_d.z() > 0 ? sample_depth(depth_m, camera.distort(camera.project(x_d)), camera, options)
                                         : std::nullopt;
        if (z) lambda = (*z - origin_d.z()) / ray_d.z();
      }
      if (!z || lambda <= 0) continue;
      x_c = lambda * ray;
    }
    g.has_depth = true;
    g.x_c = x_c;
    g.sigma_z = camera.depth_sigma(x_c.z());
  }
  return out;
}

int count_with_depth(const std::vector<KeypointGeometry>& geometry) {
  int n = 0;
  for (const auto& g : geometry) n += g.has_depth ? 1 : 0;
  return n;
}

}  // namespace vinav

// RGB-D rendering of a simulated room as a Kinect v1 sees it: ray casting through the distorted camera
// (CameraModel), Lambert shading under ceiling lights, sensor noise and blur in colour, and the Kinect depth
// model (σz = 1.425e-3·z², disparity quantisation, 0.5-4.5 m range, missing pixels at depth edges, projector
// shadows and grazing surfaces). Rows are rendered in parallel (TBB); output depends only on inputs and seeds.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/sim/scene.h"

namespace vinav::sim {

struct RenderOptions {
  // Colour
  double exposure = 0.6;              ///< linear radiance → sensor scale before gamma
  double vignetting = 0.25;           ///< relative fall-off at the image corner
  double blur_sigma_px = 0.7;         ///< optical/demosaicing blur (0 = off)
  double colour_noise_dn = 2.0;       ///< σ of the additive read noise, 8-bit DN (0 = off)
  double shot_noise = 0.25;           ///< σ of the signal-dependent noise, DN per √DN (0 = off)
  // Depth
  bool depth_noise = true;            ///< add N(0, σz(z)), σz from CameraModel::depth_sigma
  double disparity_step = 2.85e-3;    ///< quantisation of 1/z, 1/m (step in z ≈ this · z²); 0 = off
  bool depth_edges = true;            ///< drop pixels at depth discontinuities and in projector shadows
  double edge_jump_rel = 0.03;        ///< a discontinuity: |Δz| > this · z between neighbours
  double projector_baseline_m = 0.075;///< IR projector offset (to the camera's +x), sets the shadow width
  double grazing_cos_min = 0.1;       ///< |cos(incidence)| below this gives no depth (~84°); 0 = off
  double dropout = 0.001;             ///< probability of a random missing depth pixel
  /// A depth error the whole frame shares (off by default, so existing worlds and figures stay): per frame, an error
  /// of the disparity that is an offset and a tilt over the image, δ(1/z) = b0 + b1·x + b2·y with x = (u − cx)/fx,
  /// y = (v − cy)/fy, each b_k ~ N(0, σ_k²) drawn from the frame's seed and added to 1/z before the noise and the
  /// quantisation. What a frame-to-frame drift of the Kinect v1's disparity reference does; its size on the real TUM
  /// fr1 frames is measured without ground truth by tests/accuracy/vo_depth_error_accuracy.cpp (README "What the VO's
  /// covariance misses"). Unlike the per-pixel noise it does not average out over a frame's keypoints.
  double frame_disparity_offset_sigma = 0.0;  ///< σ of b0, 1/m (0 = off)
  double frame_disparity_tilt_x_sigma = 0.0;  ///< σ of b1, 1/m per unit of x (0 = off)
  double frame_disparity_tilt_y_sigma = 0.0;  ///< σ of b2, 1/m per unit of y (0 = off)
  bool IsValid(std::string* error) const;
};

/// Per-frame lighting: global gain, colour tint, and a scale per scene light (empty = all 1).
struct Lighting {
  double gain = 1.0;
  Vec3 tint = Vec3::Ones();
  std::vector<double> light_scale;
};

struct RenderedFrame {
  cv::Mat bgr;        ///< CV_8UC3
  cv::Mat depth_u16;  ///< CV_16UC1, raw = round(z · depth_scale), 0 = no depth (what the Kinect writes)
  cv::Mat depth_true; ///< CV_32FC1, exact z (m) along each pixel's ray, before any depth effect
};

class Renderer {
 public:
  /// Throws std::invalid_argument when the camera model or the options are invalid.
  Renderer(const RoomScene& scene, const CameraModel& camera, const RenderOptions& options);
  /// Renders the view of camera pose T_w_c (optical frame: x right, y down, z forward). frame_seed selects the
  /// noise; the same pose, lighting and seed give identical images.
  RenderedFrame Render(const Pose& T_w_c, std::uint64_t frame_seed, const Lighting& lighting = {}) const;
  /// Unit-free ray of pixel (u, v) in the camera frame, (x, y, 1): the undistorted normalised coordinates.
  Eigen::Vector2d pixel_ray(int u, int v) const { return rays_[static_cast<size_t>(v) * camera_.width + u]; }
  const CameraModel& camera() const { return camera_; }
  const RoomScene& scene() const { return scene_; }

 private:
  const RoomScene& scene_;
  CameraModel camera_;
  RenderOptions options_;
  std::vector<Eigen::Vector2d> rays_;  ///< per pixel, row-major
};

/// The Kinect depth model applied to exact depths: noise, quantisation, range, edges, shadows, grazing, dropout.
/// cos_incidence: CV_32FC1 |cos| between ray and surface normal (may be empty: no grazing test).
cv::Mat kinect_depth(const cv::Mat& depth_true, const cv::Mat& cos_incidence, const CameraModel& camera,
                     const RenderOptions& options, std::uint64_t seed);

}  // namespace vinav::sim

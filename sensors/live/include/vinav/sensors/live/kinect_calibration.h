// Kinect v1 geometry: the IR (depth) camera, the RGB camera, the rigid transform between them, and the raw 11-bit
// disparity → metric depth model; registration of a raw depth image into the RGB camera done by vinav itself.
//
// Default figures: Nicolas Burrus' published Kinect v1 calibration (2011), the one ROS' openni_camera and many
// papers started from:
//   IR  fx 594.214 fy 591.040 cx 339.308 cy 242.739;   RGB fx 529.215 fy 525.564 cx 328.943 cy 267.481,
//   x_rgb = R · x_ir + t with R ≈ I (0.9998 …, a rotation of ~1.2°) and t = (1.999, −0.074, −1.092) cm,
//   depth z = 1 / (c0 + c1 · raw), c0 = 3.3309495161, c1 = −0.0030711016 (raw 2047: no measurement),
// so one raw step is |c1|·z² ≈ 3.07e-3·z² m (DESIGN.md quotes ~2.85e-3·z² for Kinect v1 in general). Each
// device differs by a few pixels and millimetres: override from a camera YAML (eval/config) after calibrating
// your own unit. Lens distortion is left out (both cameras are close to pinhole at Kinect accuracy).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/disparity_model.h"
#include "vinav/sensors/geometry.h"

namespace vinav::live {

struct KinectCalibration {
  CameraModel ir;               ///< the depth (IR) camera, 640x480
  CameraModel rgb;              ///< the colour camera, 640x480
  Pose T_rgb_ir;                ///< x_rgb = T_rgb_ir * x_ir (metres)
  DisparityModel disparity;             ///< z = 1 / (c0 + c1 · raw); its defaults are Burrus' c0, c1 above
  std::uint16_t raw_invalid = 2047;     ///< raw values >= this carry no depth
  /// Checks sizes, positive focal lengths, c1 < 0 (depth grows with raw), a proper rotation; false with a reason.
  bool IsValid(std::string* error) const;
};

/// Burrus' figures above, with the depth range [0.5, 4.5] m of CameraModel.
KinectCalibration default_kinect_v1_calibration();

/// Metric depth of a raw value, 0 when raw is invalid, or the depth is non-positive or outside [ir.depth_min,
/// ir.depth_max].
double kinect_raw_to_depth(std::uint16_t raw, const KinectCalibration& calibration);
/// The raw value whose depth is nearest to z (what the device would report), clamped to [0, raw_invalid - 1].
std::uint16_t kinect_depth_to_raw(double z, const KinectCalibration& calibration);
/// Depth step between neighbouring raw values at depth z: |c1| · z².
inline double kinect_depth_step(double z, const KinectCalibration& calibration) {
  return -calibration.disparity.c1 * z * z;
}

/// Registers a raw 11-bit depth image (CV_16UC1, IR camera) into the RGB camera: each valid pixel is back-projected
/// with its metric depth, moved by T_rgb_ir, projected into the RGB image and kept where it is the nearest
/// (z-buffer). Returns CV_32FC1 metres in the RGB camera (z along its optical axis), 0 = no depth. Pixels the IR
/// camera does not see stay 0; no hole filling.
cv::Mat register_kinect_depth(const cv::Mat& raw, const KinectCalibration& calibration);

}  // namespace vinav::live

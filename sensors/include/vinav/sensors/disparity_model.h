// The raw disparity → metric depth model of a Kinect-class depth camera, depth z = 1 / (c0 + c1 · raw), and its rule,
// kept here so that the Kinect calibration (sensors/live) and the pipeline file's `kinect:` overrides (eval/config,
// which does not depend on sensors/live) check the two coefficients in one place.
#pragma once

#include <string>

namespace vinav {

/// z = 1 / (c0 + c1 · raw). Defaults: Burrus' Kinect v1 figures (see sensors/live kinect_calibration.h).
struct DisparityModel {
  double c0 = 3.3309495161;   ///< 1/m, > 0
  double c1 = -0.0030711016;  ///< 1/m per raw unit, < 0: depth grows with the raw value
  /// c0 > 0 and c1 < 0, the reasons under the keys the model is written with in a `kinect:` section:
  /// "disparity_c0: ..." and "disparity_c1: ...".
  bool IsValid(std::string* error) const;
};

}  // namespace vinav

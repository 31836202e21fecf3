// The undistorted ray of every raw pixel of a camera, for code that casts or back-projects whole images (the
// simulator's renderer, depth-image comparisons).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "vinav/sensors/camera.h"

namespace vinav {

/// Per raw pixel (u, v), row-major (index v · width + u): its normalised ray (x/z, y/z) = the undistorted pixel
/// through the pinhole, so that the point at depth z is (x·z, y·z, z).
std::vector<Eigen::Vector2d> undistorted_pixel_rays(const CameraModel& camera);

}  // namespace vinav

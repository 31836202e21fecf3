// Decodes the images of an RgbdFrame (the sensors contract itself carries only their paths and stamps).
#pragma once

#include <opencv2/core.hpp>

#include "vinav/sensors/types.h"

namespace vinav {

/// CV_8UC3 BGR. Throws vinav::InputError naming the file when it is missing, fails to decode or has the wrong
/// size/type (frame.expected_width/height; 0 accepts any size).
cv::Mat load_rgb(const RgbdFrame& frame);
/// CV_32F metres (raw / frame.depth_scale), 0 = invalid. Same errors as load_rgb().
cv::Mat load_depth(const RgbdFrame& frame);

}  // namespace vinav

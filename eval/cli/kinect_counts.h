// The Kinect driver's counts as a live run reports them: summary.json["source_counts"]["camera"] and the end line of
// `vinav live` (which reads them back from the summary, so the two never disagree).
#pragma once

#include <nlohmann/json.hpp>

#include "vinav/sensors/live/kinect_source.h"

namespace vinav {

/// {rgb_images, depth_images, pairs, dropped_in_driver_queue, unpaired_images, accelerometer_samples}.
nlohmann::json to_json(const live::KinectStats& stats);

}  // namespace vinav

// The Kinect driver's counts in the live run's summary.json.
#include "kinect_counts.h"

namespace vinav {

nlohmann::json to_json(const live::KinectStats& stats) {
  return {{"rgb_images", stats.rgb_images},   {"depth_images", stats.depth_images},
          {"pairs", stats.frames},            {"dropped_in_driver_queue", stats.dropped},
          {"unpaired_images", stats.unpaired}, {"accelerometer_samples", stats.accel_samples}};
}

}  // namespace vinav

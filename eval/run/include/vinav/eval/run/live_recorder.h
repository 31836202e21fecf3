// Recording of a live run while it runs: a TUM RGB-D folder (rgb/, depth/, rgb.txt, depth.txt, accelerometer.txt)
// plus imu.csv, camera.yaml and calibration.yaml, so that `vinav run --dataset DIR` replays it with no flags.
//
// Everything is appended and flushed as it comes: an image is written in full before its line is appended to
// rgb.txt / depth.txt (a crash never leaves a listed but partial image), IMU lines are flushed with every frame.
// recording.json says how the recording ended; it reads "running" until finish() rewrites it, so a recording cut
// short by a crash or power loss says so itself. PNG encoding runs on the recorder's own thread behind a bounded
// queue; frames that find it full are dropped and counted (the disk is too slow), never blocking the capture.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "vinav/sensors/camera.h"
#include "vinav/sensors/geometry.h"
#include "vinav/sensors/imu_params.h"
#include "vinav/sensors/types.h"

namespace vinav {

struct LiveRecorderOptions {
  CameraModel camera;               ///< written to camera.yaml (the colour camera the depth is registered to)
  CameraImuCalibration calibration; ///< written to calibration.yaml
  bool imu = false;                 ///< write imu.csv
  bool accelerometer = false;       ///< write accelerometer.txt (the Kinect's)
  std::size_t queue = 64;           ///< frames waiting for PNG encoding
  int png_compression = 1;          ///< zlib level (1: fast)
};

struct LiveRecorderCounts {
  std::uint64_t frames = 0, frames_dropped = 0, imu_samples = 0, accel_samples = 0;
};

/// Depth in metres → the 16-bit image written to depth/ (round(z · scale), saturated), and back to metres exactly
/// as the data-set reader decodes it. A live run feeds the front end the round trip, so that replaying the
/// recording reproduces it bit for bit.
cv::Mat depth_to_u16(const cv::Mat& depth_m, double scale);
cv::Mat u16_to_depth(const cv::Mat& depth_u16, double scale);

class LiveRecorder {
 public:
  /// Creates dir (which must not hold a recording already) and the files. Throws InputError.
  LiveRecorder(const std::filesystem::path& dir, const LiveRecorderOptions& options);
  ~LiveRecorder();
  LiveRecorder(const LiveRecorder&) = delete;
  LiveRecorder& operator=(const LiveRecorder&) = delete;

  /// bgr: CV_8UC3; depth_u16: CV_16UC1 at camera.depth_scale. Thread-safe; never blocks on the disk.
  void add_frame(Timestamp t_rgb, const cv::Mat& bgr, Timestamp t_depth, const cv::Mat& depth_u16);
  void add_imu(const ImuSample& s);
  void add_accel(Timestamp t, const Vec3& accel);
  /// Writes what is queued, closes the files and rewrites recording.json with `ended` (why the run stopped).
  /// Idempotent. Throws InputError if a write failed (the first failure, with the file).
  void finish(const std::string& ended);
  LiveRecorderCounts counts() const;
  const std::filesystem::path& dir() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vinav

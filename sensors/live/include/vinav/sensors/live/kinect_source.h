// A live Kinect v1 through libfreenect: RGB 640x480 and raw 11-bit depth paired into frames, depth converted to
// metres and registered to the RGB camera by vinav (kinect_calibration.h), and the accelerometer; a capture thread
// feeding a bounded queue. Image stamps are the device's own frame times (a 32-bit counter at 60 MHz shared by colour
// and depth, unwrapped) mapped onto the host clock by DeviceClockMapper: software time-stamping as in the paper's
// section 7, but without the arrival jitter of USB transfers and a busy host, so colour and depth pair by when they
// were exposed, not by when they were handed over. The raw counters are kept beside them for diagnosis.
//
// Drop policy: the frame queue holds queue_capacity pairs; when the consumer falls behind, the oldest waiting pair
// is dropped (counted in KinectStats::dropped): a live pipeline wants the freshest image, never a backlog. Images
// that find no partner within max_pair_gap are dropped too (KinectStats::unpaired).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vinav/sensors/live/host_clock.h"
#include "vinav/sensors/live/kinect_calibration.h"
#include "vinav/sensors/types.h"

namespace vinav::live {

/// Unwraps the Kinect's 32-bit 60 MHz frame counter (it wraps every 71.6 s) into nanoseconds from the first image.
/// Colour and depth callbacks may come slightly out of order, so a step is read as signed.
class KinectTickUnwrapper {
 public:
  static constexpr double kTicksPerSecond = 60e6;
  Timestamp unwrap_ns(std::uint32_t ticks) {
    if (have_) total_ += static_cast<std::int32_t>(ticks - last_);
    have_ = true;
    last_ = ticks;
    return static_cast<Timestamp>(static_cast<double>(total_) * (1e9 / kTicksPerSecond));
  }

 private:
  bool have_ = false;
  std::uint32_t last_ = 0;
  std::int64_t total_ = 0;
};

struct KinectOptions {
  int device_index = 0;
  std::size_t queue_capacity = 2;                     ///< frame pairs waiting for the consumer
  std::chrono::milliseconds max_pair_gap{20};         ///< colour/depth stamps closer than this are a pair (TUM: 20 ms)
  std::chrono::milliseconds stall_timeout{2000};      ///< no image for this long: the device is taken as unplugged
  bool accelerometer = true;                          ///< read the accelerometer after every depth image
  KinectCalibration calibration = default_kinect_v1_calibration();
  bool IsValid(std::string* error) const;
};

struct KinectFrame {
  Timestamp t_rgb = 0, t_depth = 0;                   ///< device frame times on the host clock
  std::uint32_t device_rgb = 0, device_depth = 0;     ///< libfreenect's frame timestamps (60 MHz ticks)
  cv::Mat bgr;                                        ///< CV_8UC3
  cv::Mat raw_depth;                                  ///< CV_16UC1, 11-bit disparity in the IR camera, 2047 = none
  cv::Mat depth;                                      ///< CV_32FC1 metres registered to the RGB camera, 0 = none
};

struct KinectAccelSample {
  Timestamp t = 0;                                    ///< host clock
  Vec3 accel = Vec3::Zero();                          ///< m/s^2 in the device's accelerometer axes (libfreenect)
  std::int16_t raw[3] = {0, 0, 0};                    ///< counts, FREENECT_COUNTS_PER_G = 819 per g
};

struct KinectStats {
  std::uint64_t rgb_images = 0, depth_images = 0;     ///< received from libfreenect
  std::uint64_t frames = 0;                           ///< pairs queued
  std::uint64_t dropped = 0;                          ///< pairs dropped because the queue was full
  std::uint64_t unpaired = 0;                         ///< images dropped without a partner
  std::uint64_t accel_samples = 0;
  bool accelerometer_available = true;                ///< false when only the camera could be opened
};

class KinectSource {
 public:
  enum class Status { Frame, Timeout, Ended };

  /// Opens the device (throws DeviceError: NotFound when libfreenect sees no Kinect, Busy when it cannot be
  /// opened — another program holds it, or no permission —, Io when libusb fails) and starts the capture thread.
  KinectSource(const KinectOptions& options, const HostClock& clock);
  ~KinectSource();
  KinectSource(const KinectSource&) = delete;
  KinectSource& operator=(const KinectSource&) = delete;

  /// The next frame pair, its depth registered here (in the caller's thread, so capture never waits for it).
  /// Timeout when none arrived in time; Ended after stop(). Throws DeviceError(Unplugged) once the device has
  /// failed mid-run and every frame captured before the failure has been handed out.
  Status next(KinectFrame* out, std::chrono::milliseconds timeout);
  /// Moves the accelerometer samples captured since the last call into *out (appended); returns how many.
  std::size_t take_accel(std::vector<KinectAccelSample>* out);
  /// Stops streaming and joins the capture thread (idempotent).
  void stop();
  KinectStats stats() const;
  const KinectOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vinav::live

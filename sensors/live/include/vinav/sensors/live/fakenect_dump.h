// Writes fakenect recordings (the replay format of libfreenect's `fakenect` library and `fakenect-record`), so that
// KinectSource can be run end to end with no Kinect: LD_LIBRARY_PATH=<libdir>/fakenect FAKENECT_PATH=<dump>.
//
// Format (libfreenect 0.5.3, fakenect/fakenect.c): INDEX.txt lists one file name per line, replayed in order, one
// per freenect_process_events() call. A name is "<type>-<seconds>-<device timestamp>-…" (parsed with
// "%c-%lf-%u-%*s"); fakenect sleeps so that consecutive records keep their spacing in <seconds>.
//   r-…  "P6 640 480 255\n" + 640·480·3 bytes RGB
//   d-…  "P5 640 480 65535\n" + 640·480 uint16 raw 11-bit depth in host byte order (2047 = no depth)
//   a-…  the raw bytes of freenect_raw_tilt_state (accelerometer counts, tilt angle, tilt status)
// fakenect exits the process on a missing or malformed file, always reports one device, and stops (returns -1 from
// freenect_process_events) after the last record: run it in a child process.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

namespace vinav::live {

class FakenectDumpWriter {
 public:
  /// Creates dir (and INDEX.txt in it). Throws vinav::InputError when it cannot be written.
  explicit FakenectDumpWriter(const std::filesystem::path& dir);
  /// t_s: the recording's clock in seconds (only differences matter); device_ts: the device frame timestamp.
  void add_rgb(double t_s, std::uint32_t device_ts, const cv::Mat& bgr);        ///< CV_8UC3 640x480, BGR
  void add_depth(double t_s, std::uint32_t device_ts, const cv::Mat& raw);      ///< CV_16UC1 640x480
  void add_accel(double t_s, std::uint32_t device_ts, std::int16_t x, std::int16_t y, std::int16_t z);
  int records() const { return records_; }

 private:
  void add(char type, double t_s, std::uint32_t device_ts, const char* ext, const std::string& header,
           const void* data, std::size_t size);
  std::filesystem::path dir_;
  std::ofstream index_;
  int records_ = 0;
};

}  // namespace vinav::live

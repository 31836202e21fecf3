// FakenectDumpWriter: INDEX.txt plus one PPM / PGM / tilt-state file per record, flushed as written.
#include "vinav/sensors/live/fakenect_dump.h"

#include <libfreenect.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "vinav/sensors/errors.h"

namespace vinav::live {

FakenectDumpWriter::FakenectDumpWriter(const std::filesystem::path& dir) : dir_(dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  index_.open(dir_ / "INDEX.txt", std::ios::binary | std::ios::trunc);
  if (!index_) throw InputError(dir_ / "INDEX.txt", 0, "cannot create the fakenect index");
}

void FakenectDumpWriter::add(char type, double t_s, std::uint32_t device_ts, const char* ext,
                             const std::string& header, const void* data, std::size_t size) {
  char name[96];
  std::snprintf(name, sizeof name, "%c-%.6f-%u-%06d.%s", type, t_s, device_ts, records_, ext);
  std::ofstream out(dir_ / name, std::ios::binary | std::ios::trunc);
  out << header;
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw InputError(dir_ / name, 0, "cannot write the fakenect record");
  index_ << name << '\n' << std::flush;
  if (!index_) throw InputError(dir_ / "INDEX.txt", 0, "cannot append to the fakenect index");
  ++records_;
}

void FakenectDumpWriter::add_rgb(double t_s, std::uint32_t device_ts, const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3 && bgr.cols == 640 && bgr.rows == 480);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  add('r', t_s, device_ts, "ppm", "P6 640 480 255\n", rgb.data, rgb.total() * rgb.elemSize());
}

void FakenectDumpWriter::add_depth(double t_s, std::uint32_t device_ts, const cv::Mat& raw) {
  CV_Assert(raw.type() == CV_16UC1 && raw.cols == 640 && raw.rows == 480);
  const cv::Mat r = raw.isContinuous() ? raw : raw.clone();
  add('d', t_s, device_ts, "pgm", "P5 640 480 65535\n", r.data, r.total() * r.elemSize());
}

void FakenectDumpWriter::add_accel(double t_s, std::uint32_t device_ts, std::int16_t x, std::int16_t y,
                                   std::int16_t z) {
  freenect_raw_tilt_state state{};
  state.accelerometer_x = x;
  state.accelerometer_y = y;
  state.accelerometer_z = z;
  state.tilt_status = TILT_STATUS_STOPPED;
  add('a', t_s, device_ts, "dump", "", &state, sizeof state);
}

}  // namespace vinav::live

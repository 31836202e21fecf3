// XsensImuConverter: sample time unwrapping and mapping, packet-loss counting, increments → rates.
#include "vinav/sensors/live/xsens_imu.h"

#include <cmath>
#include <string>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/geometry.h"

namespace vinav::live {

bool XsensImuOptions::IsValid(std::string* error) const {
  return FieldCheck(error).number("output_rate_hz", output_rate_hz, Bounds::open_closed(0.0, 4000.0)).ok();
}

std::optional<ImuSample> XsensImuConverter::convert(const XsensMtData2& p, Timestamp arrival) {
  if (p.packet_counter) {
    if (have_counter_) {
      const std::uint16_t step = static_cast<std::uint16_t>(*p.packet_counter - last_counter_);
      if (step > 1 && step < 0x8000) lost_packets_ += step - 1u;  // a huge step is a restart, not a loss
    }
    have_counter_ = true;
    last_counter_ = *p.packet_counter;
  }
  double dt = 1.0 / options_.output_rate_hz;
  if (p.sample_time_fine) {
    const std::uint32_t ticks = *p.sample_time_fine;
    if (have_time_) {
      const std::uint32_t d = ticks - last_ticks_;  // modulo 2^32: unwraps the counter
      device_ns_ += static_cast<Timestamp>(d) * 100000;
      if (d > 0 && d < 0x80000000u) dt = d / xsens::kSampleTimeFineHz;
    } else {
      device_ns_ = static_cast<Timestamp>(ticks) * 100000;
    }
    have_time_ = true;
    last_ticks_ = ticks;
  }
  ImuSample s;
  if (p.rate_of_turn && p.acceleration) {
    s.gyro = *p.rate_of_turn;
    s.accel = *p.acceleration;
  } else if (p.delta_q && p.delta_v) {
    s.gyro = so3_log(*p.delta_q) / dt;
    s.accel = *p.delta_v / dt;
  } else {
    return std::nullopt;
  }
  s.t = (options_.use_device_clock && p.sample_time_fine) ? mapper_.map(device_ns_, arrival) : arrival;
  if (s.t <= last_stamp_ && last_stamp_ != 0) s.t = last_stamp_ + 1;  // strictly increasing, as readers require
  last_stamp_ = s.t;
  return s;
}

}  // namespace vinav::live

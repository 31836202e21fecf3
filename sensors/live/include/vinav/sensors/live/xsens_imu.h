// MTData2 packets → ImuSample: rates from rate of turn + acceleration, or from delta-q / delta-v over the sample
// interval; stamps from the device's sample time fine mapped onto the host clock (else the arrival time).
#pragma once

#include <cstdint>
#include <optional>

#include "vinav/sensors/live/host_clock.h"
#include "vinav/sensors/live/xsens_mt.h"
#include "vinav/sensors/types.h"

namespace vinav::live {

struct XsensImuOptions {
  /// Output rate configured on the MT; the sample interval for delta-q / delta-v when no sample time is sent.
  double output_rate_hz = 100.0;
  /// Stamp with the device's sample time fine mapped to the host clock (DeviceClockMapper) when the packets carry
  /// it; false: the host arrival time of each packet.
  bool use_device_clock = true;
  bool IsValid(std::string* error) const;
};

class XsensImuConverter {
 public:
  explicit XsensImuConverter(const XsensImuOptions& options = {}) : options_(options) {}
  /// The sample of one packet, or nullopt when it holds neither (rate of turn and acceleration) nor (delta-q and
  /// delta-v). arrival: host stamp of the packet.
  std::optional<ImuSample> convert(const XsensMtData2& packet, Timestamp arrival);
  /// Packets the packet counter says were lost (gaps), over the whole stream.
  std::uint64_t lost_packets() const { return lost_packets_; }

 private:
  XsensImuOptions options_;
  DeviceClockMapper mapper_;
  bool have_time_ = false;
  std::uint32_t last_ticks_ = 0;
  Timestamp device_ns_ = 0;  // unwrapped sample time fine, ns
  bool have_counter_ = false;
  std::uint16_t last_counter_ = 0;
  std::uint64_t lost_packets_ = 0;
  Timestamp last_stamp_ = 0;
};

}  // namespace vinav::live

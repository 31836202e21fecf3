// The one clock every live sensor is stamped in: host time, software time-stamping as in the paper (section 7).
//
// Stamps are nanoseconds since the Unix epoch (so recordings look like TUM's), but they advance with the
// monotonic clock: the epoch offset is read once, when the HostClock is made, so an NTP step during a run cannot
// make stamps jump or go backwards. Sources take a HostClock& so that the camera and the IMU share it.
#pragma once

#include <chrono>

#include "vinav/sensors/types.h"

namespace vinav::live {

class HostClock {
 public:
  HostClock();
  /// Now, in ns since the epoch, monotonic.
  Timestamp now() const;
  /// The stamp of a steady_clock time point (e.g. taken by a driver thread).
  Timestamp stamp(std::chrono::steady_clock::time_point t) const;

 private:
  std::chrono::steady_clock::time_point steady0_;
  Timestamp epoch0_ns_ = 0;
};

/// Maps a device's sample clock onto the host clock: t_host = t_device + offset, where offset follows the
/// smallest observed (arrival − device time) — the sample that travelled with the least delay — and leaks upward
/// by at most max_drift (ns per ns) so that a device clock running slow is followed. Arrival jitter from USB and
/// serial buffering then does not reach the stamps, and the mapped stamps never exceed the arrival time.
class DeviceClockMapper {
 public:
  explicit DeviceClockMapper(double max_drift = 200e-6) : max_drift_(max_drift) {}
  /// device_ns: the device's own clock (any origin, unwrapped); arrival_ns: host stamp when the sample arrived.
  Timestamp map(Timestamp device_ns, Timestamp arrival_ns);
  void reset() { have_ = false; }

 private:
  double max_drift_;
  bool have_ = false;
  Timestamp offset_ = 0, last_device_ = 0;
};

}  // namespace vinav::live

// HostClock (epoch-anchored monotonic stamps) and DeviceClockMapper (device sample clock → host clock).
#include "vinav/sensors/live/host_clock.h"

#include <algorithm>
#include <cmath>


namespace vinav::live {

HostClock::HostClock()
    : steady0_(std::chrono::steady_clock::now()),
      epoch0_ns_(std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count()) {}

Timestamp HostClock::stamp(std::chrono::steady_clock::time_point t) const {
  return epoch0_ns_ + std::chrono::duration_cast<std::chrono::nanoseconds>(t - steady0_).count();
}

Timestamp HostClock::now() const { return stamp(std::chrono::steady_clock::now()); }

Timestamp DeviceClockMapper::map(Timestamp device_ns, Timestamp arrival_ns) {
  const Timestamp observed = arrival_ns - device_ns;
  if (!have_) {
    have_ = true;
    offset_ = observed;
  } else {
    const Timestamp dt = std::max<Timestamp>(0, device_ns - last_device_);
    const Timestamp leak = static_cast<Timestamp>(std::llround(max_drift_ * static_cast<double>(dt)));
    offset_ = std::min(offset_ + leak, observed);
  }
  last_device_ = device_ns;
  return device_ns + offset_;
}

}  // namespace vinav::live

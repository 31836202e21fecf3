// Interpolation at arbitrary stamps: IMU samples linearly, poses by slerp + linear position.
#include "vinav/sensors/interpolation.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace vinav {

ImuSample interpolate_imu(const ImuSample& a, const ImuSample& b, Timestamp t) {
  if (!(a.t < b.t) || t < a.t || t > b.t)
    throw std::invalid_argument("interpolate_imu: need a.t < b.t and a.t <= t <= b.t (a.t=" + std::to_string(a.t) +
                                ", b.t=" + std::to_string(b.t) + ", t=" + std::to_string(t) + ")");
  // Differences of int64 first: stamps near 1.4e18 ns would lose precision as doubles.
  const double s = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  ImuSample out;
  out.t = t;
  out.gyro = (1.0 - s) * a.gyro + s * b.gyro;
  out.accel = (1.0 - s) * a.accel + s * b.accel;
  return out;
}

std::optional<ImuSample> interpolate_imu(const std::vector<ImuSample>& samples, Timestamp t) {
  if (samples.empty() || t < samples.front().t || t > samples.back().t) return std::nullopt;
  const auto it = std::lower_bound(samples.begin(), samples.end(), t,
                                   [](const ImuSample& s, Timestamp x) { return s.t < x; });
  if (it->t == t) return *it;
  return interpolate_imu(*(it - 1), *it, t);
}

std::optional<StampedPose> interpolate_pose(const std::vector<StampedPose>& poses, Timestamp t,
                                            Timestamp max_gap_ns) {
  if (poses.empty() || t < poses.front().t || t > poses.back().t) return std::nullopt;
  const auto it = std::lower_bound(poses.begin(), poses.end(), t,
                                   [](const StampedPose& s, Timestamp x) { return s.t < x; });
  if (it->t == t) return *it;
  const StampedPose& a = *(it - 1);
  const StampedPose& b = *it;
  if (!(a.t < b.t)) throw std::invalid_argument("interpolate_pose: stamps must be strictly increasing");
  if (b.t - a.t > max_gap_ns) return std::nullopt;
  const double s = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  return to_stamped(t, interpolate(to_pose(a), to_pose(b), s));
}

}  // namespace vinav

// IMU-rate trajectory through solved keyframe states (see graph_trajectory.h).
#include "vinav/estimation/graph/graph_trajectory.h"

#include <algorithm>
#include <stdexcept>

#include "vinav/estimation/rts_smoother.h"
#include "vinav/sensors/interpolation.h"

namespace vinav {

std::vector<StampedPose> imu_rate_trajectory(const std::vector<ImuSample>& imu, const std::vector<NavState>& states,
                                             const SinsOptions& options, bool blend) {
  std::vector<StampedPose> out;
  if (states.empty()) return out;
  if (imu.empty() || imu.front().t > states.front().t || imu.back().t < states.back().t)
    throw std::invalid_argument("imu_rate_trajectory: the IMU log does not cover the keyframes");
  const Sins sins(options);
  std::vector<TransitionRecord> records(blend ? states.size() : 0);
  auto it = imu.begin();
  for (size_t k = 0; k < states.size(); ++k) {
    NavState x = states[k];
    out.push_back({x.t, x.q, x.p});
    if (blend) records[k].posterior = x;
    if (k == 0 && blend) records[0].prior = x;
    if (k + 1 == states.size()) break;
    const Timestamp t1 = states[k + 1].t;
    it = std::upper_bound(it, imu.end(), x.t, [](Timestamp t, const ImuSample& s) { return t < s.t; });
    ImuSample prev = (it - 1)->t == x.t ? *(it - 1) : interpolate_imu(*(it - 1), *it, x.t);
    for (; it != imu.end() && it->t < t1; ++it) {
      sins.step(x, prev, *it);
      prev = *it;
      out.push_back({x.t, x.q, x.p});
    }
    sins.step(x, prev, it->t == t1 ? *it : interpolate_imu(*(it - 1), *it, t1));
    if (blend) records[k + 1].prior = x;
  }
  if (!blend) return out;
  SmoothedStates smoothed;
  smoothed.states = states;
  return smooth_trajectory(out, records, smoothed);
}

}  // namespace vinav

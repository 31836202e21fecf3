// IMU-rate trajectory through solved keyframe states (see graph_trajectory.h).
#include "vinav/estimation/graph/graph_trajectory.h"

#include <algorithm>
#include <stdexcept>

#include "vinav/estimation/rts_smoother.h"
#include "vinav/sensors/interpolation.h"

namespace vinav {
namespace {

using ImuIt = std::vector<ImuSample>::const_iterator;

// The IMU at t (imu.front().t <= t < imu.back().t, or t a sample stamp); *it moves to the first sample after t.
ImuSample sample_at(const std::vector<ImuSample>& imu, Timestamp t, ImuIt* it) {
  *it = std::upper_bound(*it, imu.end(), t, [](Timestamp x, const ImuSample& s) { return x < s.t; });
  const ImuIt before = *it - 1;
  return before->t == t ? *before : interpolate_imu(*before, **it, t);
}

}  // namespace

std::vector<StampedPose> imu_rate_trajectory(const std::vector<ImuSample>& imu, const std::vector<NavState>& states,
                                             const SinsOptions& options, bool blend, const Vec3* gravity_w,
                                             Timestamp t_end) {
  std::vector<StampedPose> out;
  if (states.empty()) return out;
  if (gravity_w) {
    // Into the level frame W', through the SINS there, and back.
    const Quat q_w_l = Quat::FromTwoVectors(Vec3(0, 0, -1), gravity_w->normalized());
    std::vector<NavState> level = states;
    for (NavState& x : level) {
      x.q = q_w_l.conjugate() * x.q;
      x.v = q_w_l.conjugate() * x.v;
      x.p = q_w_l.conjugate() * x.p;
    }
    std::vector<StampedPose> body = imu_rate_trajectory(imu, level, options, blend, nullptr, t_end);
    for (StampedPose& p : body) {
      p.q = q_w_l * p.q;
      p.p = q_w_l * p.p;
    }
    return body;
  }
  if (imu.empty() || imu.front().t > states.front().t || imu.back().t < states.back().t)
    throw std::invalid_argument("imu_rate_trajectory: the IMU log does not cover the keyframes");
  const Sins sins(options);
  std::vector<TransitionRecord> records(blend ? states.size() : 0);
  ImuIt it = imu.begin();
  for (size_t k = 0; k < states.size(); ++k) {
    NavState x = states[k];
    out.push_back({x.t, x.q, x.p});
    if (blend) records[k].posterior = x;
    if (k == 0 && blend) records[0].prior = x;
    if (k + 1 == states.size()) break;
    const Timestamp t1 = states[k + 1].t;
    ImuSample prev = sample_at(imu, x.t, &it);
    for (; it != imu.end() && it->t < t1; ++it) {
      sins.step(x, prev, *it);
      prev = *it;
      out.push_back({x.t, x.q, x.p});
    }
    sins.step(x, prev, it->t == t1 ? *it : interpolate_imu(*(it - 1), *it, t1));
    if (blend) records[k + 1].prior = x;
  }
  if (blend) {
    SmoothedStates smoothed;
    smoothed.states = states;
    out = smooth_trajectory(out, records, smoothed);
  }
  // Past the last state: the SINS alone (its correction is zero).
  NavState x = states.back();
  if (t_end > x.t && imu.back().t >= t_end) {
    it = imu.begin();
    ImuSample prev = sample_at(imu, x.t, &it);
    for (; it != imu.end() && it->t <= t_end; ++it) {
      sins.step(x, prev, *it);
      prev = *it;
      out.push_back({x.t, x.q, x.p});
    }
  }
  return out;
}

}  // namespace vinav

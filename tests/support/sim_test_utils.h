// Shared helpers of the simulator tests: a closed robot path and poses sampled from a trajectory at 100 Hz.
#pragma once

#include <vector>

#include "vinav/sensors/sim/trajectory.h"
#include "vinav/sensors/types.h"

namespace vinav::test {

/// Robot path options for a closed loop through the waypoints, everything else default.
inline sim::RobotPathOptions closed_loop_options() {
  sim::RobotPathOptions o;
  o.closed = true;
  return o;
}

/// The poses of tr at k · 10 ms (stamps in ns from 0) for k = 0..last, as a 100 Hz motion capture gives them.
inline std::vector<StampedPose> sample_poses_100hz(const sim::Trajectory& tr, int last) {
  std::vector<StampedPose> poses;
  for (int k = 0; k <= last; ++k) {
    const sim::KinematicState s = tr.Evaluate(k * 0.01);
    poses.push_back({static_cast<Timestamp>(k) * 10000000LL, s.q_w_b, s.p_w});
  }
  return poses;
}

}  // namespace vinav::test

// The EuRoC filter tests' common pieces: the real data read once, the filter started at the first fix, ATE against state_20hz.
#pragma once

#include <cmath>
#include <stdexcept>
#include <vector>

#include "state_errors.h"
#include "test_utils.h"
#include "vinav/estimation/fusion.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/state_csv.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav::test {

/// The real EuRoC V1_01 log, its state_20hz reference and the 1 Hz fix files of seeds 1-3 (../shared/data),
/// read once per program (accuracy runs only: unit tests use tests/data/euroc_30s).
struct EurocData {
  std::vector<ImuSample> imu;
  std::vector<StateRecord> states;
  std::vector<std::vector<StampedPose>> fixes;  // seeds 1..3
};

inline const EurocData& euroc_data() {
  static const EurocData d = [] {
    EurocData x;
    const auto dir = shared_data_path("euroc_v1_01_easy");
    x.imu = read_imu_csv(dir / "imu0.csv").samples;
    x.states = read_state_csv(dir / "state_20hz.csv");
    for (int s = 1; s <= 3; ++s)
      x.fixes.push_back(read_tum_trajectory(dir / "fixes" / ("fixes_1hz_seed" + std::to_string(s) + ".tum")).poses);
    return x;
  }();
  return d;
}

/// The filter model of the EuRoC fix runs: fixes already in W, noise gyro ×3 and accel ×10 the datasheet densities
/// (../shared/data/README.md: chosen by the innovation likelihood of seed 1; config/pipelines/euroc_v1_01.yaml).
inline FusionOptions euroc_fix_options() {
  FusionOptions o;
  o.coupling.world_is_filter_world = true;
  o.filter.gyro_noise_scale = 3.0;
  o.filter.accel_noise_scale = 10.0;
  return o;
}

/// The start at the first fix: its pose; v and biases from the nearest state row (within 1 ms) when `states` is
/// given (as the reference prototype), otherwise v from the first two fixes and zero biases.
inline NavState start_at_first_fix(const std::vector<PoseMeasurement>& fixes, const std::vector<StateRecord>* states) {
  NavState x0;
  x0.t = fixes.front().t_cur;
  x0.q = fixes.front().q;
  x0.p = fixes.front().p;
  if (!states)
    x0.v = (fixes[1].p - fixes[0].p) / ((fixes[1].t_cur - fixes[0].t_cur) * 1e-9);
  else if (!take_velocity_and_biases(*states, 1'000'000, &x0))
    throw std::runtime_error("no state row within 1 ms of the first fix");
  return x0;
}

/// Runs from start_at_first_fix over the other fixes.
inline FusionOutput run_from_first_fix(const std::vector<ImuSample>& imu, const std::vector<PoseMeasurement>& fixes,
                                       const std::vector<StateRecord>* states, const FusionOptions& o) {
  const Mat15 P0 = initial_covariance(0.01, states ? 0.02 : 0.3, 0.5 * M_PI / 180.0, o.filter.imu);
  return run_loose_fusion(imu, std::vector<PoseMeasurement>(fixes.begin() + 1, fixes.end()), o,
                          start_at_first_fix(fixes, states), P0);
}

}  // namespace vinav::test

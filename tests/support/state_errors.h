// Errors of estimated trajectories and states against a reference state table (state_20hz of EuRoC, or a simulated
// truth as StateRecords): ATE RMSE of positions, RMS of the bias errors.
#pragma once

#include <cmath>
#include <vector>

#include "vinav/estimation/sins.h"
#include "vinav/sensors/state_csv.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav::test {

/// ATE RMSE (m) of an IMU-rate body trajectory against every state row in [t0, t1], no alignment (a row counts when
/// the trajectory has a pose within 1 µs of it; *rows, when given, says how many did).
inline double ate_vs_states(const std::vector<StampedPose>& body, const std::vector<StateRecord>& states, Timestamp t0,
                            Timestamp t1, int* rows = nullptr) {
  double sum = 0;
  int n = 0;
  size_t j = 0;
  for (const StateRecord& s : states) {
    if (s.t < t0 || s.t > t1) continue;
    while (j + 1 < body.size() && body[j + 1].t <= s.t + 1000) ++j;
    if (std::llabs(body[j].t - s.t) > 1000) continue;
    sum += (body[j].p - s.p).squaredNorm();
    ++n;
  }
  if (rows) *rows = n;
  return n ? std::sqrt(sum / n) : NAN;
}

/// ATE RMSE (m) of states (e.g. one per fix epoch) against the nearest state row within 1 µs.
inline double ate_of_states(const std::vector<NavState>& xs, const std::vector<StateRecord>& states) {
  double sum = 0;
  int n = 0;
  for (const NavState& x : xs) {
    const auto s = nearest_state(states, x.t, 1000);
    if (!s) continue;
    sum += (x.p - s->p).squaredNorm();
    ++n;
  }
  return n ? std::sqrt(sum / n) : NAN;
}

/// Bias errors against state_20hz's biases (themselves an estimate, by the OpenVINS authors): RMS per axis and RMS of
/// the norm over the states within 1 µs of one of `epochs` (e.g. the fix stamps) that have a state row within 1 µs.
struct BiasErrors {
  Vec3 bg_axis = Vec3::Zero(), ba_axis = Vec3::Zero();  ///< rad/s, m/s²
  double bg = 0, ba = 0;                                 ///< RMS of |error|
  int n = 0;
};
inline BiasErrors bias_errors(const std::vector<NavState>& xs, const std::vector<StateRecord>& states,
                              const std::vector<Timestamp>& epochs) {
  BiasErrors e;
  size_t k = 0;
  for (const NavState& x : xs) {
    while (k + 1 < epochs.size() && epochs[k + 1] <= x.t + 1000) ++k;
    if (epochs.empty() || std::llabs(epochs[k] - x.t) > 1000) continue;
    const auto s = nearest_state(states, x.t, 1000);
    if (!s) continue;
    e.bg_axis += (x.bg - s->bg).cwiseAbs2();
    e.ba_axis += (x.ba - s->ba).cwiseAbs2();
    ++e.n;
  }
  if (e.n == 0) return e;
  e.bg = std::sqrt(e.bg_axis.sum() / e.n);
  e.ba = std::sqrt(e.ba_axis.sum() / e.n);
  e.bg_axis = (e.bg_axis / e.n).cwiseSqrt();
  e.ba_axis = (e.ba_axis / e.n).cwiseSqrt();
  return e;
}

}  // namespace vinav::test

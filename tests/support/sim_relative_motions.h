// What a consistent VO would hand the filter on a simulated run (no rendering): relative camera motions from the
// truth with white noise of the covariance they are told, and the relative EKF that fuses them. Shared by the
// consistency programs (fusion_nees_accuracy, filter_batch_nees_accuracy).
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "sim_polygon_run.h"
#include "vinav/estimation/fusion.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav::test {

struct RelativeMotions {
  std::vector<PoseMeasurement> measurements;  ///< the first only starts the chain (t_ref = t_cur), then motions
  std::vector<size_t> at;                     ///< the IMU sample index of each
};

/// A camera frame every `period_s` of IMU time; each motion from the last frame perturbed by per-axis σ (m, rad),
/// drawn from n01 with rng in the order dp x, y, z, dθ x, y, z.
inline RelativeMotions noisy_relative_motions(const SimPolygonRun& run, double period_s, double sigma_m,
                                              double sigma_rad, std::mt19937_64& rng,
                                              std::normal_distribution<double>& n01) {
  const Pose T_b_c = sim::default_T_b_c();
  const size_t step = static_cast<size_t>(std::llround(period_s * run.synth.rate_hz));
  RelativeMotions r;
  Mat6 cov = Mat6::Zero();
  cov.diagonal() << Vec3::Constant(sigma_m * sigma_m), Vec3::Constant(sigma_rad * sigma_rad);
  for (size_t k = step; k < run.imu.size(); k += step) {
    const Pose T_w_c = run.truth(k).pose() * T_b_c;
    PoseMeasurement m;
    m.t_cur = run.imu[k].t;
    m.cov = cov;
    if (r.measurements.empty()) {
      m.t_ref = m.t_cur, m.q = T_w_c.q, m.p = T_w_c.p;
    } else {
      Vec6 d;
      for (int i = 0; i < 6; ++i) d[i] = (i < 3 ? sigma_m : sigma_rad) * n01(rng);
      const Pose T_cc = ((run.truth(r.at.back()).pose() * T_b_c).inverse() * T_w_c).boxplus(d);
      m.t_ref = run.imu[r.at.back()].t, m.q = T_cc.q, m.p = T_cc.p;
    }
    r.measurements.push_back(m);
    r.at.push_back(k);
  }
  return r;
}

/// The relative EKF of these programs: the run's IMU model, stochastic clones, no robust weighting, fading off, the
/// posterior covariance of every epoch recorded.
inline FusionOptions relative_ekf_options(const ImuNoiseParams& noise) {
  FusionOptions o;
  o.filter.imu = noise;
  o.filter.robust.mode = RobustOptions::Mode::Off;
  o.coupling.mode = CouplingOptions::Mode::Relative;
  o.coupling.T_b_c = sim::default_T_b_c();
  o.record_imu_rate = false;
  o.record_covariance = true;
  return o;
}

}  // namespace vinav::test

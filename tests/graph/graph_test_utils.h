// Shared fixtures of the graph tests: a smooth synthetic IMU log, a noise model, the exact world the SINS makes of it,
// its fixes, and residual/perturbation helpers for numeric Jacobians in the vinav error state.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <stdexcept>

#include "vinav/estimation/coupling.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/graph_options.h"
#include "vinav/estimation/sins.h"
#include "vinav/sensors/gravity.h"

namespace vinav::test {

/// n + 1 samples at rate_hz from t0: smooth sinusoidal rates and specific forces (about 1 g up), no noise.
inline std::vector<ImuSample> smooth_imu(int n, double rate_hz = 200.0, Timestamp t0 = 1'000'000'000) {
  std::vector<ImuSample> imu(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double t = k / rate_hz;
    imu[k].t = t0 + static_cast<Timestamp>(std::llround(k * 1e9 / rate_hz));
    imu[k].gyro = Vec3(0.3 * std::sin(1.1 * t), -0.2 * std::cos(0.7 * t + 0.3), 0.5 * std::sin(0.4 * t + 1.0));
    imu[k].accel = Vec3(0.8 * std::sin(0.9 * t), 0.5 * std::cos(1.3 * t), 9.81 + 0.4 * std::sin(2.0 * t));
  }
  return imu;
}

/// The same log with white noise of the given densities (discrete σ = density·√rate), seeded.
inline std::vector<ImuSample> noisy(std::vector<ImuSample> imu, double gyro_density, double accel_density,
                                    double rate_hz, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double sg = gyro_density * std::sqrt(rate_hz), sa = accel_density * std::sqrt(rate_hz);
  for (ImuSample& s : imu) {
    s.gyro += sg * Vec3(n(rng), n(rng), n(rng));
    s.accel += sa * Vec3(n(rng), n(rng), n(rng));
  }
  return imu;
}

inline ProcessNoise test_noise() {
  ProcessNoise q;
  q.gyro_var_rate = std::pow(1.7e-3, 2);
  q.accel_var_rate = std::pow(2.0e-2, 2);
  q.bg_var_rate = std::pow(2e-5, 2);
  q.ba_var_rate = std::pow(3e-3, 2);
  return q;
}

inline NavState some_state(Timestamp t) {
  NavState x;
  x.t = t;
  x.q = so3_exp(Vec3(0.3, -1.2, 2.0));
  x.v = Vec3(0.4, -0.2, 0.1);
  x.p = Vec3(1.0, 2.0, 0.5);
  x.bg = Vec3(0.01, -0.02, 0.005);
  x.ba = Vec3(0.05, 0.1, -0.08);
  return x;
}

constexpr double kDeg = M_PI / 180.0;

// Truth: the SINS run over a smooth log from a known state, so every IMU factor is exact.
struct World {
  std::vector<ImuSample> imu;
  std::vector<NavState> truth;  // after every sample
  const NavState& at(Timestamp t) const {
    for (const NavState& x : truth)
      if (x.t == t) return x;
    throw std::out_of_range("no truth state at that stamp");
  }
};

/// The SINS from x over every sample: the state after each (the truth of an exact log); `sins` sets the bias model.
inline std::vector<NavState> sins_truth(const std::vector<ImuSample>& imu, NavState x, const SinsOptions& options = {}) {
  const Sins sins(options);
  std::vector<NavState> truth = {x};
  for (size_t k = 1; k < imu.size(); ++k) {
    sins.step(x, imu[k - 1], imu[k]);
    truth.push_back(x);
  }
  return truth;
}

inline World make_world(double seconds, const SinsOptions& sins = {}) {
  World w;
  w.imu = smooth_imu(static_cast<int>(seconds * 200));
  NavState x = some_state(w.imu.front().t);
  w.truth = sins_truth(w.imu, x, sins);
  return w;
}

/// A world that moves like a robot: p, v of about a metre and 0.5 m/s, yaw-like rotation about a fixed tilted axis at
/// 0.1-0.7 rad/s; its IMU (200 Hz, no noise, no bias) sampled from the analytic motion, the truth the SINS over it.
inline World moving_world(double seconds, double rate_hz = 200.0, Timestamp t0 = 1'000'000'000) {
  const Vec3 axis = Vec3(0.2, -0.1, 1.0).normalized();
  const Vec3 g(0, 0, -kStandardGravity);
  auto psi = [](double t) { return 0.6 * std::sin(0.6 * t) + 0.3 * t; };
  World w;
  for (int k = 0; k <= static_cast<int>(seconds * rate_hz); ++k) {
    const double t = k / rate_hz;
    const Vec3 a(-0.24 * std::sin(0.4 * t), 0.25 * std::cos(0.5 * t), -0.098 * std::sin(0.7 * t));
    ImuSample s;
    s.t = t0 + static_cast<Timestamp>(std::llround(k * 1e9 / rate_hz));
    s.gyro = axis * (0.36 * std::cos(0.6 * t) + 0.3);
    s.accel = so3_exp(axis * psi(t)).conjugate() * (a - g);
    w.imu.push_back(s);
  }
  NavState x;
  x.t = t0;
  x.q = so3_exp(axis * psi(0));
  x.p = Vec3(0, 0, 0);
  x.v = Vec3(0.6, 0.0, 0.14);
  w.truth = sins_truth(w.imu, x);
  return w;
}

/// Exact fixes every `every` samples after the start, stamped `stamp_shift_ns` after the truth's stamp (a camera
/// clock behind the IMU by td is a shift of −td), with the σ they are told.
inline std::vector<PoseMeasurement> exact_fixes(const World& w, int every, Timestamp stamp_shift_ns = 0,
                                                double sigma_m = 0.01, double sigma_rad = 0.5 * kDeg) {
  std::vector<StampedPose> poses;
  for (size_t k = every; k < w.truth.size(); k += every)
    poses.push_back({w.truth[k].t + stamp_shift_ns, w.truth[k].q, w.truth[k].p});
  return pose_fixes(poses, sigma_m, sigma_rad);
}

inline GraphOptions test_options() {
  GraphOptions o;
  o.coupling.world_is_filter_world = true;
  o.huber_probability = 0;  // linear algebra checks compare plain least squares
  return o;
}

inline Mat15 start_cov() { return initial_covariance(0.01, 0.05, 0.5 * kDeg, ImuNoiseParams{}); }

inline constexpr double kGravity[3] = {0, 0, -kStandardGravity};

/// Residual of one factor at the given keyframes (gravity constant, the time offset at td).
inline Eigen::VectorXd factor_residual(const Factor& f, const std::vector<GraphKeyframe>& kfs, double td = 0.0) {
  std::vector<const double*> params;
  for (const FactorBlock& b : f.blocks)
    params.push_back(b.block == KeyframeBlock::Gravity      ? kGravity
                     : b.block == KeyframeBlock::TimeOffset ? &td
                                                            : kfs[b.keyframe].block(b.block));
  Eigen::VectorXd r(f.cost->num_residuals());
  EXPECT_TRUE(f.cost->Evaluate(params.data(), r.data(), nullptr));
  return r;
}

/// The keyframes moved by d in the vinav error state (15 per keyframe; entries beyond are ignored).
inline std::vector<GraphKeyframe> perturbed(const std::vector<GraphKeyframe>& kfs, const Eigen::VectorXd& d) {
  std::vector<GraphKeyframe> out = kfs;
  for (size_t k = 0; k < kfs.size(); ++k)
    out[k] = GraphKeyframe::from(kfs[k].state().boxplus(d.segment<kErrorDim>(kErrorDim * static_cast<int>(k))));
  return out;
}

}  // namespace vinav::test

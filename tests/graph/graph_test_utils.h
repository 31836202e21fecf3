// Shared fixtures of the graph tests: a smooth synthetic IMU log and a noise model.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "vinav/estimation/sins.h"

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

}  // namespace vinav::test

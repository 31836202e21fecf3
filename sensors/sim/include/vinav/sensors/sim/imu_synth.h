// IMU synthesis from a trajectory: exact specific force and angular rate, plus white noise and bias drift per
// ImuNoiseParams, one seeded std::mt19937 per noise stream (runs repeat for a seed).
//
// Clocks: the trajectory runs in true time = the camera clock; t_imu = t_cam + td (DESIGN.md "Frames"), so the
// sample stamped s (IMU clock) measures the motion at camera time s − td.
// Model (Kalibr/EuRoC convention): ω̃ = ω_b + b_g + n_g, ã = R_w_bᵀ (a_w − g_w) + b_a + n_a, g_w = (0, 0, −g);
// n ~ N(0, density²/Δt) per axis; b_{k+1} = b_k + random_walk·√Δt·N(0, 1) (or first-order Gauss-Markov when
// the time constant is > 0); b_0 ~ N(0, bias_init_sigma²) per axis.
#pragma once

#include <cstdint>
#include <vector>

#include "vinav/sensors/gravity.h"
#include "vinav/sensors/imu_params.h"
#include "vinav/sensors/sim/trajectory.h"
#include "vinav/sensors/types.h"

namespace vinav::sim {

struct ImuSynthOptions {
  double rate_hz = 100.0;        ///< sample rate (the paper's Xsens: 100 Hz)
  double gravity_mps2 = kStandardGravity;  ///< |g|, g_w = (0, 0, −gravity)
  double td_s = 0.0;             ///< camera–IMU time offset, t_imu = t_cam + td
  Timestamp t0 = 0;              ///< camera-clock stamp of trajectory time 0, ns
  bool white_noise = true;       ///< add n_g, n_a
  bool bias_drift = true;        ///< random walk / Gauss-Markov on the biases
  bool initial_bias = true;      ///< draw b_0 from the init sigmas (else b_0 = 0)
  std::uint64_t seed = 1;        ///< seeds the four streams (gyro noise, accel noise, gyro bias, accel bias)
  bool IsValid(std::string* error) const;
};

/// The true biases at each sample (for tests and for the data set's truth file).
struct ImuBiasSample {
  Timestamp t = 0;  ///< IMU clock
  Vec3 gyro = Vec3::Zero(), accel = Vec3::Zero();
};

/// Exact (noise-free) specific force and angular rate of a body state.
ImuSample ideal_imu(const KinematicState& body, double gravity_mps2, Timestamp t);

/// Samples at stamps t0 + td + k/rate (IMU clock), k = 0.. while the true time k/rate stays within the trajectory.
/// Throws std::invalid_argument on invalid options or noise parameters. biases, when given, receives one entry per
/// sample.
std::vector<ImuSample> synthesize_imu(const Trajectory& body, const ImuNoiseParams& noise,
                                      const ImuSynthOptions& options, std::vector<ImuBiasSample>* biases = nullptr);

/// An Xsens MTi-class unit, the figures of config/imus/xsens_mti.yaml (MTi-100 datasheet: gyro 0.01 °/s/√Hz,
/// 10 °/h in-run bias; accel 60 µg/√Hz, 15 µg; biases Gauss-Markov with τ = 100 s); 100 Hz. The default when no
/// IMU file is given.
ImuNoiseParams xsens_mti_noise();

}  // namespace vinav::sim

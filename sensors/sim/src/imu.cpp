// IMU synthesis: exact specific force / angular rate of a trajectory, plus white noise and bias drift.
#include <cmath>
#include <random>
#include <stdexcept>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/sim/imu_synth.h"

namespace vinav::sim {

bool ImuSynthOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("rate_hz", rate_hz, Bounds::open_closed(0.0, 10000.0))
      .number("gravity_mps2", gravity_mps2, Bounds::closed_open(0.0, 100.0))
      .member("", CameraImuCalibration{Pose(), td_s})  // the calibration's td_s rule, one place
      .ok();
}

ImuSample ideal_imu(const KinematicState& body, double gravity_mps2, Timestamp t) {
  ImuSample s;
  s.t = t;
  s.gyro = body.omega_b;
  s.accel = body.q_w_b.conjugate() * (body.a_w - Vec3(0.0, 0.0, -gravity_mps2));
  return s;
}

std::vector<ImuSample> synthesize_imu(const Trajectory& body, const ImuNoiseParams& noise,
                                      const ImuSynthOptions& options, std::vector<ImuBiasSample>* biases) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("IMU synthesis options: " + why);
  if (!noise.IsValid(&why)) throw std::invalid_argument("IMU noise parameters: " + why);
  const Timestamp dt_ns = static_cast<Timestamp>(std::llround(1e9 / options.rate_hz));
  const double dt = static_cast<double>(dt_ns) * 1e-9;
  const Timestamp td_ns = static_cast<Timestamp>(std::llround(options.td_s * 1e9));
  const Timestamp span_ns = static_cast<Timestamp>(std::floor(body.duration() * 1e9 + 0.5));
  const std::int64_t count = span_ns / dt_ns + 1;

  // One generator per stream, seeded from (seed, stream) so that changing one stream leaves the others alone.
  auto make_rng = [&](std::uint32_t stream) {
    std::seed_seq seq{static_cast<std::uint32_t>(options.seed), static_cast<std::uint32_t>(options.seed >> 32),
                      stream, 0x5eedu};
    return std::mt19937(seq);
  };
  std::mt19937 rng_gyro = make_rng(1), rng_accel = make_rng(2), rng_bg = make_rng(3), rng_ba = make_rng(4);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto draw3 = [&](std::mt19937& rng) {
    const double x = normal(rng), y = normal(rng), z = normal(rng);
    return Vec3(x, y, z);
  };

  Vec3 bg = Vec3::Zero(), ba = Vec3::Zero();
  if (options.initial_bias) {
    bg = noise.gyro_bias_init_sigma * draw3(rng_bg);
    ba = noise.accel_bias_init_sigma * draw3(rng_ba);
  }
  const double sg = noise.gyro_noise_density / std::sqrt(dt), sa = noise.accel_noise_density / std::sqrt(dt);
  // Bias step: random walk, or exact discretisation of a first-order Gauss-Markov process.
  auto bias_step = [&](double rw, double tau, double* phi) {
    if (tau <= 0.0) {
      *phi = 1.0;
      return rw * std::sqrt(dt);
    }
    *phi = std::exp(-dt / tau);
    return rw * std::sqrt(0.5 * tau * (1.0 - *phi * *phi));
  };
  double phi_g = 1.0, phi_a = 1.0;
  const double step_g = bias_step(noise.gyro_random_walk, noise.gyro_bias_tau, &phi_g);
  const double step_a = bias_step(noise.accel_random_walk, noise.accel_bias_tau, &phi_a);

  std::vector<ImuSample> out;
  out.reserve(static_cast<size_t>(count));
  if (biases) {
    biases->clear();
    biases->reserve(static_cast<size_t>(count));
  }
  for (std::int64_t k = 0; k < count; ++k) {
    const Timestamp t_true = options.t0 + k * dt_ns;
    const KinematicState st = body.Evaluate(static_cast<double>(k * dt_ns) * 1e-9);
    ImuSample s = ideal_imu(st, options.gravity_mps2, t_true + td_ns);
    // Draw every stream every sample, so that switching one term off leaves the other sequences unchanged.
    const Vec3 ng = draw3(rng_gyro), na = draw3(rng_accel);
    s.gyro += bg;
    s.accel += ba;
    if (options.white_noise) {
      s.gyro += sg * ng;
      s.accel += sa * na;
    }
    if (!s.gyro.allFinite() || !s.accel.allFinite())
      throw std::invalid_argument("IMU synthesis produced a non-finite sample at " + std::to_string(t_true) + " ns");
    out.push_back(s);
    if (biases) biases->push_back({s.t, bg, ba});
    const Vec3 wg = draw3(rng_bg), wa = draw3(rng_ba);
    if (options.bias_drift) {
      bg = phi_g * bg + step_g * wg;
      ba = phi_a * ba + step_a * wa;
    }
  }
  return out;
}

ImuNoiseParams xsens_mti_noise() {
  // The same figures as config/imus/xsens_mti.yaml (which derives them from the MTi-100 datasheet).
  ImuNoiseParams p;
  p.name = "xsens_mti (built-in, = config/imus/xsens_mti.yaml)";
  p.rate_hz = 100.0;
  p.gyro_noise_density = 1.745329e-4;  // rad/s/√Hz   (0.01 °/s/√Hz)
  p.gyro_random_walk = 6.856301e-6;    // rad/s²/√Hz  (Gauss-Markov, σ_b = 10 °/h, τ = 100 s)
  p.accel_noise_density = 5.883990e-4; // m/s²/√Hz    (60 µg/√Hz)
  p.accel_random_walk = 2.080305e-5;   // m/s³/√Hz    (Gauss-Markov, σ_b = 15 µg, τ = 100 s)
  p.gyro_bias_tau = 100.0;
  p.accel_bias_tau = 100.0;
  p.gyro_bias_init_sigma = 0.01;       // rad/s
  p.accel_bias_init_sigma = 0.1;       // m/s²
  return p;
}

}  // namespace vinav::sim

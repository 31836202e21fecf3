// IMU preintegration by the SINS' own step and transition (see preintegration.h).
#include "vinav/estimation/graph/preintegration.h"

#include <algorithm>
#include <stdexcept>

#include "vinav/sensors/interpolation.h"

namespace vinav {
namespace {

// The integrator of the deltas: the user's discretisation, constant gravity (removed afterwards), no Earth rate, and
// the noise model's bias correlation times, so that the deltas see the bias decay within the interval as the SINS does.
SinsOptions delta_options(SinsOptions o, const ProcessNoise& noise) {
  o.gravity = SinsOptions::Gravity::Constant;
  o.earth_rate = false;
  o.gyro_bias_tau_s = noise.bg_tau;
  o.accel_bias_tau_s = noise.ba_tau;
  return o;
}

}  // namespace

bool ImuPreintegration::IsSupported(const SinsOptions& sins, const ProcessNoise& noise, std::string* why) {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (sins.earth_rate) return fail("preintegration does not model the Earth rate (sins earth_rate must be off)");
  // The SINS' own τ is 0 unless a caller set the IMU model's (with_bias_model); any other value is a second model.
  if ((sins.gyro_bias_tau_s > 0 && sins.gyro_bias_tau_s != noise.bg_tau) ||
      (sins.accel_bias_tau_s > 0 && sins.accel_bias_tau_s != noise.ba_tau))
    return fail("the SINS bias tau differs from the IMU noise model's gyro_bias_tau / accel_bias_tau");
  return true;
}

ImuPreintegration::ImuPreintegration(const SinsOptions& sins, const ProcessNoise& noise, const ImuSample& first,
                                     const Vec3& bg, const Vec3& ba)
    : sins_(delta_options(sins, noise)), noise_(noise), t_start_(first.t), last_(first), bg_(bg), ba_(ba) {
  noise_.bg_var_rate = 0.0;  // the bias process noise is the bias factor's
  noise_.ba_var_rate = 0.0;
  g0_ = sins_.gravity(Vec3::Zero());
  delta_.t = first.t;
  delta_.bg = bg;
  delta_.ba = ba;
}

void ImuPreintegration::integrate(const ImuSample& s) {
  PhiStep F;
  sins_.step(delta_, last_, s, &F);
  F.apply_left(J_);
  F.apply_left(P_);  // P ← Φ P Φᵀ as Φ (Φ P)ᵀ, P symmetric
  P_.transposeInPlace();
  F.apply_left(P_);
  noise_.add_step(F.h, P_);
  last_ = s;
  dt_ = static_cast<double>(s.t - t_start_) * 1e-9;
  dq_ = delta_.q;
  dv_ = delta_.v - g0_ * dt_;
  dp_ = delta_.p - 0.5 * g0_ * dt_ * dt_;
}

void ImuPreintegration::corrected(const Vec3& bg, const Vec3& ba, Quat* dq, Vec3* dv, Vec3* dp) const {
  const Vec3 dbg = bg - bg_, dba = ba - ba_;
  *dp = dp_ + J_.block<3, 3>(kDp, kBg) * dbg + J_.block<3, 3>(kDp, kBa) * dba;
  *dv = dv_ + J_.block<3, 3>(kDv, kBg) * dbg + J_.block<3, 3>(kDv, kBa) * dba;
  *dq = (dq_ * so3_exp(J_.block<3, 3>(kPhi, kBg) * dbg)).normalized();
}

NavState ImuPreintegration::predict(const NavState& x_i) const {
  Quat dq;
  Vec3 dv, dp;
  corrected(x_i.bg, x_i.ba, &dq, &dv, &dp);
  const Vec3 g = gravity(x_i.p);
  NavState x = x_i;
  x.t = t_end();
  x.q = (x_i.q * dq).normalized();
  x.v = x_i.v + g * dt_ + x_i.q * dv;
  x.p = x_i.p + x_i.v * dt_ + 0.5 * g * dt_ * dt_ + x_i.q * dp;
  x.bg = ProcessNoise::bias_decay(noise_.bg_tau, dt_) * x_i.bg;  // the bias factor's mean (1 for a random walk)
  x.ba = ProcessNoise::bias_decay(noise_.ba_tau, dt_) * x_i.ba;
  return x;
}

ImuPreintegration preintegrate(const std::vector<ImuSample>& imu, Timestamp t0, Timestamp t1,
                               const SinsOptions& sins, const ProcessNoise& noise, const Vec3& bg, const Vec3& ba) {
  if (!(t1 > t0)) throw std::invalid_argument("preintegrate: interval end must be after its start");
  if (imu.empty() || imu.front().t > t0 || imu.back().t < t1)
    throw std::invalid_argument("preintegrate: the IMU log does not cover the interval [" + std::to_string(t0) +
                                ", " + std::to_string(t1) + "] ns");
  auto after = [&](Timestamp t) {
    return std::upper_bound(imu.begin(), imu.end(), t, [](Timestamp x, const ImuSample& s) { return x < s.t; });
  };
  auto it = after(t0);  // first sample strictly after t0
  const ImuSample first = (it - 1)->t == t0 ? *(it - 1) : interpolate_imu(*(it - 1), *it, t0);
  ImuPreintegration pre(sins, noise, first, bg, ba);
  for (; it != imu.end() && it->t < t1; ++it) pre.integrate(*it);
  const ImuSample& next = *it;  // it->t >= t1 (covered)
  pre.integrate(next.t == t1 ? next : interpolate_imu(*(it - 1), next, t1));
  return pre;
}

}  // namespace vinav

// On-manifold IMU preintegration between two keyframes, with the SINS' own discretisation (estimation/sins.h).
//
// Between keyframes i and j (T = t_j − t_i) the IMU samples are integrated in the frame of B at t_i, with the
// linearisation biases b̂_g, b̂_a, by exactly Sins::step (two-sample coning/sculling, trapezoid position) started
// at R = I, v = 0, p = 0, so that, with g constant over the interval,
//   R_j = R_i ΔR,   v_j = v_i + g T + R_i Δv,   p_j = p_i + v_i T + ½ g T² + R_i Δp
// reproduces the SINS over the same samples (to rounding; the test bounds it at 1e-9).
// Error of the deltas, [δΔp, δΔv, δΔφ] (9), with the vinav convention ΔR = ΔR̂·Exp(δΔφ), Δv = Δv̂ + δΔv, ...:
// it propagates with the first nine rows and columns of the SINS' PhiStep, and its covariance with the SINS'
// ProcessNoise (white gyro and accel noise; the bias process noise is a factor of its own). The bias Jacobians are the
// bias columns of Π PhiStep, so for a bias b = b̂ + δb at t_i, to first order:
//   Δp(b) = Δp̂ + J_p_bg δb_g + J_p_ba δb_a,  Δv(b) likewise,  ΔR(b) = ΔR̂·Exp(J_φ_bg δb_g).
// Biases: random walk (τ = 0, constant over the interval) or first-order Gauss-Markov with the noise model's τ
// (ProcessNoise::bg_tau, ba_tau: the IMU config's): the bias then decays within the interval, b(t) = e^{−(t−t_i)/τ} b_i,
// exactly as the SINS step decays it, and the bias Jacobians carry that decay (the deltas stay affine in b_i).
// Not modelled (rejected by ImuPreintegration::IsSupported): the Earth rate. Normal
// gravity is taken at keyframe i's height for the whole interval (|dg/dz| = 3.1e-6 s⁻²: < 2e-6 m per metre of climb
// over one second).
#pragma once

#include <string>
#include <vector>

#include "vinav/estimation/sins.h"

namespace vinav {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

/// The preintegrated IMU measurement between two keyframes.
class ImuPreintegration {
 public:
  /// Starts at sample `first` (the sample at t_i) with linearisation biases bg, ba. The noise is that of the filter
  /// (ProcessNoise::from with its scales); its bias τ sets the decay, its bias densities are ignored here.
  ImuPreintegration(const SinsOptions& sins, const ProcessNoise& noise, const ImuSample& first, const Vec3& bg,
                    const Vec3& ba);
  /// True when the SINS options can be preintegrated (no Earth rate; a SINS bias τ, if set, the noise model's); else
  /// the reason.
  static bool IsSupported(const SinsOptions& sins, const ProcessNoise& noise, std::string* why);

  /// Integrates up to sample s (s.t > the last stamp). No allocation.
  void integrate(const ImuSample& s);

  double dt() const { return dt_; }
  Timestamp t_start() const { return t_start_; }
  Timestamp t_end() const { return last_.t; }
  const Quat& delta_q() const { return dq_; }
  const Vec3& delta_v() const { return dv_; }
  const Vec3& delta_p() const { return dp_; }
  const Vec3& bias_gyro() const { return bg_; }
  const Vec3& bias_accel() const { return ba_; }
  /// Covariance of [δΔp, δΔv, δΔφ].
  Mat9 covariance() const { return P_.topLeftCorner<9, 9>(); }
  /// ∂[Δp; Δv; Δφ] / ∂[b_g, b_a] (9×6), columns b_g then b_a.
  Eigen::Matrix<double, 9, 6> bias_jacobian() const { return J_.topRightCorner<9, 6>(); }

  /// The deltas for biases bg, ba, first-order from the linearisation biases.
  void corrected(const Vec3& bg, const Vec3& ba, Quat* dq, Vec3* dv, Vec3* dp) const;
  /// The state at t_end predicted from x_i (its biases used through the first-order correction, and decayed to t_end
  /// when Gauss-Markov), g at x_i.
  NavState predict(const NavState& x_i) const;
  /// Gravity used for this interval (the SINS' gravity at the given start position).
  Vec3 gravity(const Vec3& p_i) const { return sins_.gravity(p_i); }

 private:
  Sins sins_;
  ProcessNoise noise_;
  Timestamp t_start_ = 0;
  ImuSample last_;
  NavState delta_;  // the SINS state of the integration (R = ΔR, v, p with the gravity of delta_'s own SINS)
  Vec3 g0_;         // that gravity, removed from v and p
  Vec3 bg_, ba_;
  double dt_ = 0.0;
  Quat dq_ = Quat::Identity();
  Vec3 dv_ = Vec3::Zero(), dp_ = Vec3::Zero();
  Mat15 J_ = Mat15::Identity();  // Π PhiStep
  Mat15 P_ = Mat15::Zero();      // covariance of the error state (the bias block stays zero)
};

/// Preintegrates the samples of a sorted log over [t0, t1], interpolating the IMU at both ends when t0 or t1 falls
/// between samples. Throws std::invalid_argument when the log does not cover [t0, t1] or t1 <= t0.
ImuPreintegration preintegrate(const std::vector<ImuSample>& imu, Timestamp t0, Timestamp t1,
                               const SinsOptions& sins, const ProcessNoise& noise, const Vec3& bg, const Vec3& ba);

}  // namespace vinav

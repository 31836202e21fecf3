// Quaternion strapdown inertial navigation (SINS) at the IMU rate, with the discrete error-state transition and noise.
//
// Nominal state (NavState): orientation q = R_w_b, velocity v and position p of B in W, gyro and accel biases.
// Error state, 15: x = [δp, δv, φ, δb_g, δb_a] with the vinav convention R = R̂·Exp(φ), p = p̂ + δp,
// v = v̂ + δv, b = b̂ + δb  (NavState::boxplus / boxminus, boxplus(x, boxminus(x, y)) == y).
//
// One step from sample a (time t_a) to sample b (t_b), h = t_b − t_a, bias-corrected rates ω_a, ω_b and specific
// forces f_a, f_b, both modelled linear over the step (DESIGN.md "Time"):
//   sub-increments  Δθ₁ = h(3ω_a + ω_b)/8, Δθ₂ = h(ω_a + 3ω_b)/8, Δv₁, Δv₂ likewise from f;
//   attitude        φ_step = Δθ₁ + Δθ₂ + ⅔ Δθ₁×Δθ₂          (two-sample coning; = h(ω_a+ω_b)/2 + h²/12 ω_a×ω_b)
//                   R_b = Exp(−ω_ie h)·R_a·Exp(φ_step)         (Earth rate only when configured)
//   velocity        Δv = Δv₁+Δv₂ + ½ Δθ×(Δv₁+Δv₂) + ⅔ (Δθ₁×Δv₂ + Δv₁×Δθ₂)   (rotation + two-sample sculling)
//                   v_b = v_a + R_a Δv + (g − 2 ω_ie×v_a) h
//   position        p_b = p_a + (v_a + v_b) h / 2               (trapezoid)
//   biases          b_b = e^{−h/τ} b_a (first-order Gauss-Markov), b_b = b_a (random walk, τ = 0).
// The error-state transition of exactly this step is PhiStep (checked against numeric Jacobians in the tests).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "vinav/sensors/geometry.h"
#include "vinav/sensors/gravity.h"
#include "vinav/sensors/imu_params.h"
#include "vinav/sensors/types.h"

namespace vinav {

using Vec15 = Eigen::Matrix<double, 15, 1>;
using Mat15 = Eigen::Matrix<double, 15, 15>;

/// Offsets of the error-state blocks.
enum ErrorIndex : int { kDp = 0, kDv = 3, kPhi = 6, kBg = 9, kBa = 12, kErrorDim = 15 };

/// The nominal navigation state of the body B in the world W (gravity along −z): the state's fields (t, q = R_w_b,
/// v and p in W, gyro and accel biases; sensors' StateRecord, also a state CSV row) with the error-state operations.
struct NavState : StateRecord {
  Pose pose() const { return Pose(q, p); }
  /// Applies an error x = [δp, δv, φ, δb_g, δb_a]: p + δp, v + δv, q·Exp(φ), b + δb.
  NavState boxplus(const Vec15& x) const;
  /// The error that takes *this to other: other == boxplus(result).
  Vec15 boxminus(const NavState& other) const;
};

struct SinsOptions {
  enum class Gravity { Constant, Normal };
  Gravity gravity = Gravity::Constant;  ///< Normal = Somigliana normal gravity at latitude and height
  double gravity_mps2 = kStandardGravity;  ///< |g| of the constant model
  bool earth_rate = false;              ///< include Earth rotation; needs latitude_deg and heading_deg
  double latitude_deg = 0.0;            ///< geodetic latitude (normal gravity, Earth rate)
  double height_m = 0.0;                ///< ellipsoidal height of the world origin (normal gravity)
  double heading_deg = 0.0;             ///< true heading of the world x axis (deg from north, clockwise) for Earth rate
  bool coning_sculling = true;          ///< false = plain first-order increments (for comparison only)
  double gyro_bias_tau_s = 0.0;         ///< Gauss-Markov time constant of the gyro bias (0 = random walk)
  double accel_bias_tau_s = 0.0;        ///< as above, accelerometer
  bool IsValid(std::string* error) const;
};

/// The SINS options with the IMU model's bias correlation times (the filter's and the graph's one bias model).
SinsOptions with_bias_model(SinsOptions sins, const ImuNoiseParams& imu);

/// Somigliana normal gravity (m/s², positive) at geodetic latitude and ellipsoidal height (free-air correction).
double normal_gravity(double latitude_deg, double height_m);
/// Earth rate ω_ie in W (x = heading_deg from north, clockwise; z up) for the options (zero unless earth_rate).
Vec3 earth_rate_in_world(const SinsOptions& options);

/// The 3×3 blocks of the one-step error-state transition Φ_i (all others zero or identity, see the header text).
struct PhiStep {
  double h = 0.0;
  Mat3 pv, pphi, pbg, pba;  ///< position row: δp_b = δp_a + pv δv_a + pphi φ_a + pbg δb_g + pba δb_a
  Mat3 vv, vphi, vbg, vba;  ///< velocity row
  Mat3 phiphi, phibg;       ///< attitude row
  double fg = 1.0, fa = 1.0;  ///< bias decays e^{−h/τ}
  /// The dense 15×15 matrix.
  Mat15 matrix() const;
  /// X ← Φ_i X, using the block structure (about a third of the dense product's work).
  void apply_left(Mat15& X) const;
};

/// Discrete process noise of one step (diagonal blocks and the position–velocity coupling), for the densities.
struct ProcessNoise {
  double gyro_var_rate = 0, accel_var_rate = 0;  ///< σ² density² per second (white noise)
  double bg_var_rate = 0, ba_var_rate = 0;       ///< random-walk density²
  double bg_tau = 0, ba_tau = 0;                 ///< 0 = random walk
  static ProcessNoise from(const ImuNoiseParams& imu, double gyro_scale = 1.0, double accel_scale = 1.0);
  /// The bias model over an interval h: b(t+h) = decay·b(t) + w, w ~ N(0, variance) per axis. Random walk (τ = 0):
  /// decay 1, variance q·h. First-order Gauss-Markov: decay e^{−h/τ}, variance σ_ss²(1 − e^{−2h/τ}) with the
  /// steady-state σ_ss² = q·τ/2 (q: the driving density², *_var_rate); τ → ∞ tends to the random walk.
  static double bias_decay(double tau, double h) { return tau > 0 ? std::exp(-h / tau) : 1.0; }
  static double bias_variance(double var_rate, double tau, double h) {
    return tau > 0 ? 0.5 * var_rate * tau * -std::expm1(-2.0 * h / tau) : var_rate * h;
  }
  /// Q_acc ← Q_acc + Q_i(h) (added after Φ_i Q_acc Φ_iᵀ).
  void add_step(double h, Mat15& Q) const;
};

/// Strapdown integrator; holds only options and the derived constants (no per-sample allocation).
class Sins {
 public:
  explicit Sins(SinsOptions options = {});
  /// Gravity vector in W at position p.
  Vec3 gravity(const Vec3& p) const;
  /// Advances x from sample a to sample b (x.t must equal a.t; afterwards x.t == b.t). If phi is given, fills the
  /// error-state transition of this step, evaluated at the state before it.
  void step(NavState& x, const ImuSample& a, const ImuSample& b, PhiStep* phi = nullptr) const;
  const SinsOptions& options() const { return options_; }

 private:
  SinsOptions options_;
  Vec3 omega_ie_ = Vec3::Zero();
};

}  // namespace vinav

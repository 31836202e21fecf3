// Error-state AFEKF on the SINS: 15 error states, Φ/Q accumulated between epochs, robust Joseph updates, clones.
//
// Between two measurement epochs the nominal NavState is propagated at the IMU rate (Sins::step) and the filter
// accumulates Φ = Π Φ_i and Q_acc (Φ_i Q_acc Φ_iᵀ + Q_i) without touching P. At an epoch (DESIGN.md "AFEKF,
// precisely"): S₀ = H P⁻₀ Hᵀ + R with P⁻₀ = Φ P⁺ Φᵀ + Q_acc; the fading factor(s) from FadingEstimator;
// P⁻ = Φ Λ½ P⁺ Λ½ Φᵀ + Q_acc; S, NIS; the robust rule (R down-weighted above χ²(dof, p_huber), a gross outlier
// above χ²(dof, p_reject) rejected but never two epochs in a row); Joseph update; injection into the nominal state;
// reset Jacobian; symmetrise and positive-definiteness check. All of that algebra lives in StateCovariance.
//
// Per-group fading scales the pose (δp, φ, and the clones), velocity and bias blocks of P⁺ before the transition
// (cross-covariances by √(λᵢλⱼ)): the block whose share of H Φ P⁺ Φᵀ Hᵀ each λ was estimated from. While clones
// exist (relative coupling) the pose block and the clones are not faded: absolute position and yaw are unobservable
// there, and fading them every epoch grows their variance as λᵏ until P is numerically singular (measured on EuRoC).
//
// Stochastic clones (relative coupling): the pose [δp, φ] at an earlier stamp is appended to the error state
// (6 each); it does not move with Φ and its covariance is kept jointly with the 15 states.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "vinav/estimation/fading.h"
#include "vinav/estimation/rts_smoother.h"
#include "vinav/estimation/sins.h"
#include "vinav/sensors/imu_params.h"

namespace vinav {

/// How an epoch whose NIS is large is treated (DESIGN.md step 5).
///
/// The weight above c: with d = √NIS and k = √c, the Huber M-estimator's IRLS weight is ψ(d)/d = k/d, so R is
/// scaled by √(NIS / c): the correction an epoch makes stays bounded but does not vanish. DESIGN.md's literal
/// "R scaled by NIS / c" is the weight k²/d² of a redescending (Cauchy-like) loss: the correction falls as 1/d, so
/// when P is too small (process-model mismatch) every epoch looks like an outlier and the filter stops correcting
/// (measured on EuRoC: a gyro bias jump with Q/100 diverged to 2.8 m ATE). Kept as an option for that comparison.
struct RobustOptions {
  enum class Mode { Off, Huber, HardGate };
  enum class Weight { Huber, Redescending };
  Mode mode = Mode::Huber;                  ///< Off: every epoch applied as is; HardGate: reject above p_reject
  Weight weight = Weight::Huber;            ///< Huber: R × √(NIS / c); Redescending: R × NIS / c
  double huber_probability = 0.99;          ///< c = χ²(dof, p): above it R is down-weighted
  double reject_probability = 1.0 - 1e-9;   ///< gross outlier threshold
  bool allow_consecutive_rejections = false;  ///< false: never reject two epochs in a row (Huber mode)
  /// Two gross epochs in a row are taken as process-model mismatch: from the second on, epochs are applied with
  /// weight 1 until one has NIS ≤ c again (Huber mode; measured on EuRoC: without it, a bias jump with Q/100 made
  /// the robust EKF diverge while the plain EKF did not).
  bool gross_twice_is_mismatch = true;
  /// A gross epoch is Huber-weighted, not rejected, when the filter has had no measurement update for longer than
  /// this (s; 0: always the rule above): after a visual outage the prediction has drifted, and the first measurement
  /// across it (a motion from the last frame before it) is the one that bridges it (measured: the 30 Hz polygon's
  /// motion across a 5 s outage had NIS 77 and was rejected). Zero-velocity and ground-vehicle updates do not count.
  double no_rejection_after_coast_s = 2.0;
  bool IsValid(std::string* error) const;
};

struct FilterOptions {
  ImuNoiseParams imu;                 ///< densities and bias model (τ = 0: random walk)
  double gyro_noise_scale = 1.0;      ///< × gyro white-noise density in Q (model mismatch is real: EuRoC needs ~3)
  double accel_noise_scale = 1.0;     ///< × accel white-noise density in Q (EuRoC: ~10)
  double q_scale = 1.0;               ///< × the whole Q (the "Q too small" experiment uses 0.01)
  SinsOptions sins;                   ///< gravity model, Earth rate
  FadingOptions fading;               ///< off = plain EKF through the same code
  RobustOptions robust;
  int max_clones = 4;                 ///< oldest clone dropped beyond this
  /// 1: EKF. Above 1: iterated EKF for measurements that come with their model (the pose couplings): the
  /// measurement re-linearised at the updated estimate, at most this many linearisations (see update).
  int max_iterations = 1;
  bool IsValid(std::string* error) const;
};

/// Outcome of one measurement epoch, one row of filter.csv.
struct EpochReport {
  enum class Outcome { Applied, HuberWeighted, Rejected, Coasting };
  enum class CovarianceStatus { Ok, NotFinite, NotPositiveDefinite };
  Timestamp t = 0;
  int dof = 0;                  ///< 0 for a coasting epoch
  double nis0 = 0.0;            ///< before fading
  double nis = 0.0;             ///< after fading (recorded for every epoch)
  double log_det_s = 0.0;       ///< ln det S (after fading): −2 ln L of the innovation = NIS + ln det S + m ln 2π
  double weight = 1.0;          ///< robust weight: √(c / NIS) (Huber) or c / NIS (redescending); 1 = plain
  int linearisations = 1;       ///< of the measurement in its update (above 1: iterated)
  /// The fading factors applied to the pose, velocity and bias blocks (equal unless per-group; the pose factor is 1
  /// while clones are present, because the pose block is then not faded).
  Eigen::Vector3d lambdas = Eigen::Vector3d::Ones();
  Outcome outcome = Outcome::Applied;
  CovarianceStatus covariance = CovarianceStatus::Ok;
  Vec15 sigmas = Vec15::Zero();  ///< √diag(P) after the epoch
  Vec15 prior_sigmas = Vec15::Zero();  ///< √diag(P⁻) before its update (after fading; = sigmas when coasting)
  bool gated() const { return outcome == Outcome::Rejected; }
};
const char* to_string(EpochReport::Outcome outcome);

/// The one place for covariance algebra: P (15 + 6·clones) private; propagate, update, inject, reset, check.
class StateCovariance {
 public:
  void reset(const Mat15& P0);
  int dim() const { return static_cast<int>(P_.rows()); }
  const Eigen::MatrixXd& matrix() const { return P_; }
  /// P ← Φ Λ½ P Λ½ Φᵀ + Q on the 15 states (clones: Φ = I, Q = 0); scale = √λ per state, size dim().
  void propagate(const Mat15& Phi, const Mat15& Q, const Eigen::VectorXd& sqrt_scale);
  /// dx = K r with K = P Hᵀ S⁻¹, P unchanged (an iterated update's intermediate steps).
  Eigen::VectorXd correction(const Eigen::VectorXd& r, const Eigen::MatrixXd& H, const Eigen::MatrixXd& S) const;
  /// Joseph form: P ← (I − KH) P (I − KH)ᵀ + K R Kᵀ; returns dx = K r. S is H P Hᵀ + R (already computed).
  Eigen::VectorXd joseph_update(const Eigen::VectorXd& r, const Eigen::MatrixXd& H, const Eigen::MatrixXd& R,
                                const Eigen::MatrixXd& S);
  /// After injecting dx: P ← G P Gᵀ with G = I except Jr(δφ) on each rotation block (state and clones).
  void apply_reset(const Eigen::VectorXd& dx);
  /// Appends a clone of the current pose error [δp, φ] (fully correlated with the state).
  void add_clone();
  /// Appends a pose block whose error is J·[δp; φ] of the current pose plus an independent error of covariance own.
  void add_clone(const Mat6& J, const Mat6& own);
  /// Adds Q to the covariance of clone `index` (a random walk of that pose between epochs).
  void add_clone_noise(int index, const Mat6& Q);
  void remove_clone(int index);
  /// Symmetrises and checks finiteness and positive definiteness.
  EpochReport::CovarianceStatus symmetrize_and_check();
  /// The reset Jacobian itself (for tests): identity with Jr(δφ) on the rotation blocks.
  static Eigen::MatrixXd reset_jacobian(const Eigen::VectorXd& dx);

 private:
  Eigen::MatrixXd P_;
};

/// A linearised measurement: residual r = z ⊟ h(x̂) (so r ≈ H δx + noise), Jacobian over the full error state.
struct LinearMeasurement {
  Eigen::VectorXd r;
  Eigen::MatrixXd H;  ///< r.size() × filter.error_dim()
  Eigen::MatrixXd R;
};

/// A measurement's model: the measurement linearised at another estimate of the state and the clones (same z, same
/// error-state size). Given to update, it makes the update iterated (FilterOptions::max_iterations).
using MeasurementModel = std::function<LinearMeasurement(const NavState& x, const std::vector<StampedPose>& clones)>;

class ErrorStateFilter {
 public:
  explicit ErrorStateFilter(FilterOptions options);
  /// Starts at x0 (x0.t = first.t) with covariance P0; `first` is the IMU sample at x0.t.
  void initialize(const NavState& x0, const Mat15& P0, const ImuSample& first);
  /// Records every fold of the transition into P (epochs, rejections, coasting) for rts_smooth; set before
  /// initialize (which records the start). Null = no log. Not for runs with clones.
  void set_transition_log(std::vector<TransitionRecord>* log) { log_ = log; }
  bool initialized() const { return initialized_; }
  /// Mechanizes from the last sample to s (s.t > last stamp), accumulating Φ and Q. No allocation.
  void propagate(const ImuSample& s);
  /// Mechanizes to t (last stamp < t <= next.t) with the IMU interpolated linearly between the last sample and next.
  void propagate_to(Timestamp t, const ImuSample& next);

  const NavState& state() const { return x_; }
  Timestamp time() const { return x_.t; }
  /// The current covariance of the 15 states (Φ P⁺ Φᵀ + Q_acc since the last epoch).
  Mat15 covariance() const;
  int error_dim() const { return 15 + 6 * static_cast<int>(clones_.size()); }
  /// The stochastic clones: T_w_b at each clone's stamp (oldest first).
  const std::vector<StampedPose>& clones() const { return clones_; }
  /// Clones the current pose (stamp = time()); drops the oldest beyond max_clones.
  void add_clone();
  /// Appends a clone that is not the current pose but a pose T tied to it: its error is J·[δp; φ] of the current
  /// pose plus an independent error of covariance own (stamp = time(); e.g. the VO world's offset, coupling
  /// "offset"). Drops the oldest beyond max_clones.
  void add_clone(const Pose& T, const Mat6& J, const Mat6& own);
  /// The random walk of a clone that stands for a drifting pose: Q added to its covariance (its stamp unchanged).
  void add_clone_noise(int index, const Mat6& Q);
  /// Index of the clone at stamp t (|dt| <= tol_ns), -1 if none.
  int find_clone(Timestamp t, Timestamp tol_ns = 1000) const;
  void remove_clones_before(Timestamp t);

  /// One measurement epoch at time() (DESIGN.md steps 1–6); fading groups used for the per-group mode. m is
  /// linearised at the prediction. With its model and max_iterations > 1 the update is iterated (Gauss-Newton on the
  /// epoch's cost, prior kept): the model re-linearises at x̂⁻ ⊞ dx, the correction is recomputed from the prior with
  /// r + H dx, until it changes by less than 1e-9 or max_iterations linearisations; P is updated with the last H.
  /// Fading, NIS and the robust rule use m. The Jacobian between the two estimates' tangent spaces is taken as I.
  EpochReport update(const LinearMeasurement& m, const MeasurementModel& model = {});
  /// As update, but the epoch's V bookkeeping uses its own fading estimator (zero-velocity updates, other sizes).
  EpochReport update_auxiliary(const LinearMeasurement& m);
  /// An epoch without a measurement: P ← Φ P Φᵀ + Q, reported as Coasting.
  EpochReport coast();

  const FilterOptions& options() const { return options_; }
  const Sins& sins() const { return sins_; }
  /// The transition accumulated since the last epoch (tests and benchmarks).
  const Mat15& accumulated_phi() const { return phi_acc_; }
  const Mat15& accumulated_q() const { return q_acc_; }
  const StateCovariance& posterior() const { return cov_; }

 private:
  /// primary: a visual or fix measurement (update), which fades and restarts the coast timer of
  /// RobustOptions::no_rejection_after_coast_s; false for the auxiliary pseudo-measurements (update_auxiliary).
  EpochReport run_epoch(const LinearMeasurement& m, FadingEstimator& fading, bool primary,
                        const MeasurementModel& model = {});
  void finish_epoch();
  Vec15 sigmas() const;

  FilterOptions options_;
  Sins sins_;
  ProcessNoise noise_;
  NavState x_;
  ImuSample last_;
  Mat15 phi_acc_ = Mat15::Identity();
  Mat15 q_acc_ = Mat15::Zero();
  PhiStep step_;
  StateCovariance cov_;  ///< P⁺ at the last epoch (or the initial P)
  std::vector<StampedPose> clones_;
  FadingEstimator fading_, fading_aux_;
  std::vector<TransitionRecord>* log_ = nullptr;
  void log_prior(const Mat15& phi);
  void log_posterior();
  bool last_rejected_ = false;
  bool mismatch_ = false;  ///< in a run of gross epochs (RobustOptions::gross_twice_is_mismatch)
  Timestamp last_update_t_ = 0;  ///< the last measurement update applied (RobustOptions::no_rejection_after_coast_s)
  bool initialized_ = false;
};

}  // namespace vinav

// 2-D EKF-SLAM with state augmentation, gated nearest-neighbour (or known) data association and optional
// adaptive fading (AFEKF-SLAM), ported from Bailey & Nieto's ekfslam_v1.0.
//
// State x = (x, y, φ, l1x, l1y, l2x, l2y, ...), covariance P over the same (additive errors, heading wrapped).
// Per control step: predict with the noisy controls (vehicle block and its cross-covariances only).
// Per scan (all against the predicted state, before any update of the scan):
//   1. associate: for each observation and every map landmark j, ν = z − h_j(x) (bearing wrapped),
//      S = H P Hᵀ + R, NIS = νᵀS⁻¹ν, ND = NIS + ln det S; the landmark with NIS < gate_reject and the
//      smallest ND is associated; if none, the observation becomes a new landmark when min NIS > gate_augment,
//      otherwise it is discarded as ambiguous. Known association uses the true ids instead.
//   2. fade (AFEKF only; one λ per scan from the shared FadingEstimator, see below);
//   3. batch update of all associated observations, Cholesky form (W₁ = P Hᵀ chol(S)⁻¹, P ← P − W₁W₁ᵀ);
//   4. augment the new landmarks one after the other.
//
// Fading. Between two epochs (scans with an update or an augmentation) only the vehicle block moves, so with
// Φ = diag(Φ_v, I) and Q_acc the vehicle process noise accumulated since the last epoch,
//   P⁻ = Φ P⁺ Φᵀ + diag(Q_acc, 0)   exactly, and the faded prediction is
//   whole P:  P⁻ = λ Φ P⁺ Φᵀ + diag(Q_acc, 0);
//   vehicle:  P⁻ = D Φ P⁺ Φᵀ D + diag(Q_acc, 0),  D = diag(√λ I₃, I): the vehicle block by λ, its
//             cross-covariances with the map by √λ, the map block unchanged (P stays positive definite);
//   vehicle-block: P⁻ = Φ P⁺ Φᵀ + diag((λ − 1)(Φ P⁺ Φᵀ)_vv + Q_acc, 0): the vehicle block alone.
// The innovation dimension changes from scan to scan (2 per associated landmark), so the estimator is fed the
// dimension-normalised, S₀-whitened scalars: ν̄ = √(NIS₀/m), S̄₀ = 1, and tr(S₀⁻¹·)/m of H Q_acc Hᵀ, R and M;
// V then tracks the running mean of NIS₀/m (1 when consistent) and λ = (V̄ − q̄ − β r̄) / m̄, which at a single
// epoch equals the DESIGN.md trace ratio tr(S₀⁻¹N)/tr(S₀⁻¹M). M is H Φ P⁺ Φᵀ Hᵀ for whole-P fading; for vehicle
// fading it is the vehicle block's share H_v (Φ P⁺ Φᵀ)_vv H_vᵀ, the rest (map block, cross terms) counted as
// known, the same split as FadingEstimator::update_groups (exact for vehicle-block, where S is linear in λ; for
// vehicle the cross terms actually scale by √λ).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vinav/estimation/fading.h"
#include "vinav/estimation/slam2d/models.h"
#include "vinav/estimation/slam2d/simulator.h"

namespace vinav::slam2d {

/// Which blocks of Φ P⁺ Φᵀ the fading factor scales.
///   Whole:        all of it (the classic strong-tracking form);
///   Vehicle:      the vehicle block by λ and its cross-covariances with the map by √λ (D Φ P⁺ Φᵀ D);
///   VehicleBlock: the vehicle block alone by λ, cross-covariances unchanged. Unlike Vehicle this only ever adds
///                 uncertainty (the change is PSD, like extra process noise); D P D − P is indefinite when the
///                 vehicle and the map are correlated, so Vehicle also shrinks some directions.
enum class FadeBlocks { Whole, Vehicle, VehicleBlock };
/// "whole" | "vehicle" | "vehicle-block"; false on anything else.
bool parse_fade_blocks(const std::string& text, FadeBlocks* blocks);
const char* to_string(FadeBlocks blocks);

struct FilterOptions {
  double gate_reject = 4.0;        ///< GATE_REJECT: associate only if NIS < this (2 dof)
  double gate_augment = 25.0;      ///< GATE_AUGMENT: new landmark only if min NIS over the map > this
  bool known_association = false;  ///< SWITCH_ASSOCIATION_KNOWN: use the true landmark ids
  double q_factor = 1.0;           ///< QE = q_factor · Q (SWITCH_INFLATE_NOISE uses 2)
  double r_factor = 1.0;           ///< RE = r_factor · R (SWITCH_INFLATE_NOISE uses 8)
  FadingOptions fading;            ///< mode Off = plain EKF-SLAM (same code path, λ = 1)
  FadeBlocks fade_blocks = FadeBlocks::Whole;  ///< whole P, or the vehicle block and its cross-covariances
  bool keep_prior = false;         ///< diagnostics: keep a copy of the (faded) prior P of the last update
  bool IsValid(std::string* error) const;
};

/// How one observation of a scan was used.
struct ObservationOutcome {
  enum class Kind { Associated, NewLandmark, Discarded } kind = Kind::Discarded;
  int slot = -1;       ///< landmark slot (0-based) it updated or created
  double nis = 0.0;    ///< NIS against the associated landmark (before the update), 0 for new/discarded
};

/// What happened at one scan.
struct ScanReport {
  std::vector<ObservationOutcome> outcomes;  ///< one per observation, in order
  int associated = 0, added = 0, discarded = 0;
  bool epoch = false;       ///< an update or augmentation happened (fading bookkeeping restarts)
  double lambda = 1.0;      ///< fading factor applied (1 without update or with fading off)
  double nis = 0.0;         ///< NIS of the batch update after fading (0 without update)
  int nis_dof = 0;          ///< its dimension (2 · associated)
};

class Ekf {
 public:
  /// Q: control noise covariance (V, G); R: range-bearing noise covariance. The filter uses q_factor·Q and
  /// r_factor·R. Starts at x = (0, 0, 0) with P = 0 as the simulator. Throws std::invalid_argument on bad options.
  Ekf(FilterOptions options, const Eigen::Matrix2d& Q, const Eigen::Matrix2d& R, double wheelbase);

  /// One control step with the (noisy) controls.
  void predict(double v, double g, double dt);

  /// Association, fading, batch update and augmentation for one scan. Observation ids are used only with
  /// known association. Throws std::runtime_error when the innovation covariance is not positive definite.
  ScanReport process_scan(const std::vector<Observation>& observations);

  /// Gated nearest-neighbour association of one observation against the current state (no state change).
  ObservationOutcome associate(const RangeBearing& z) const;

  Pose2 pose() const { return x_.head<3>(); }
  Eigen::Matrix3d pose_covariance() const { return P_.topLeftCorner<3, 3>(); }
  int num_landmarks() const { return static_cast<int>((x_.size() - 3) / 2); }
  Point2 landmark(int slot) const { return x_.segment<2>(3 + 2 * slot); }
  Eigen::Matrix2d landmark_covariance(int slot) const { return P_.block<2, 2>(3 + 2 * slot, 3 + 2 * slot); }
  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }
  const FilterOptions& options() const { return options_; }
  /// The prior covariance (after fading) used by the last update; empty unless options.keep_prior.
  const Eigen::MatrixXd& last_prior() const { return prior_; }

 private:
  /// NIS and ND of z against landmark slot j at the current state.
  void association_scores(const RangeBearing& z, int j, double* nis, double* nd) const;
  /// Fades P from the scan's stacked innovation nu (H_ over the associated landmarks, S0 before fading); returns λ.
  double fade(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0);
  void augment(const RangeBearing& z);

  FilterOptions options_;
  Eigen::Matrix2d Q_, R_;  // as used by the filter (factors applied)
  double wheelbase_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  Eigen::Matrix3d Q_acc_ = Eigen::Matrix3d::Zero();  // vehicle process noise since the last epoch
  FadingEstimator fader_;
  std::vector<int> known_slot_;  // true id -> slot (known association)
  // Workspace of the batch update (sized per scan).
  Eigen::MatrixXd H_, PHt_, W1_;
  Eigen::MatrixXd prior_;
};

}  // namespace vinav::slam2d

// Adaptive fading factor λ of the AFEKF, computed once per measurement epoch (DESIGN.md "AFEKF, precisely").
// Shared by the visual-inertial filter and the 2-D EKF-SLAM so both use one implementation.
//
// At a measurement epoch with innovation ν, S₀ = H P⁻ Hᵀ + R (before fading), the estimator keeps
//   V ← ρ V + (1 − ρ) ν νᵀ           (seeded with V = S₀ at the first epoch; the seed is then updated with ν)
// and returns λ = clamp(tr(S₀⁻¹ N) / tr(S₀⁻¹ M), 1, λ_max) with N = V − H Q_acc Hᵀ − β R, M = H Φ P⁺ Φᵀ Hᵀ.
// A down-weighted epoch (weight w < 1, e.g. Huber-weighted) enters V as a weighted average:
//   V ← (1 − (1 − ρ) w) V + (1 − ρ) w ν νᵀ,
// so it moves V less, without biasing V low. Strong-tracking memory: V ← (ρ V + w ν νᵀ) / (ρ + w).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vinav {

struct FadingOptions {
  enum class Mode { Off, Single, PerGroup };
  Mode mode = Mode::Off;           ///< Off = plain EKF (λ = 1), same code path
  double rho = 0.95;               ///< forgetting factor of the innovation covariance estimate V (~20 epochs)
  double beta = 1.0;               ///< softening factor on R in N = V - H Q Hᵀ - β R
  double lambda_max = 10.0;        ///< λ is clamped to [1, lambda_max]
  bool strong_tracking_memory = false;  ///< classic (ρV + ννᵀ)/(1 + ρ) instead of ρV + (1-ρ)ννᵀ (literature only)
  bool IsValid(std::string* error) const;
};

/// "off" | "single" | "group" (also "per_group"); returns false on anything else.
bool parse_fading_mode(const std::string& text, FadingOptions::Mode* mode);
const char* to_string(FadingOptions::Mode mode);
/// The modes' names (one per mode), from the one table parse_fading_mode and to_string use.
std::vector<std::string> fading_mode_names();

/// A set of error-state indices that gets its own fading factor (per-group mode), e.g. pose = δp and φ.
struct FadingGroup {
  std::vector<int> states;
};

/// Keeps V across epochs and returns λ for one epoch (or for one block of innovation components).
class FadingEstimator {
 public:
  explicit FadingEstimator(FadingOptions options = {}) : options_(options) {}
  /// nu: innovation; S0 = H P⁻ Hᵀ + R before fading; HQHt = H Q_acc Hᵀ; R; M = H Φ P⁺ Φᵀ Hᵀ.
  /// weight in (0, 1] down-weights an epoch's contribution to V (Huber-weighted epochs).
  /// Returns λ in [1, lambda_max] (1 when mode is Off; V is still tracked).
  /// V is reseeded when the innovation dimension changes.
  double update(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0, const Eigen::MatrixXd& HQHt,
                const Eigen::MatrixXd& R, const Eigen::MatrixXd& M, double weight = 1.0);

  /// One factor per state group (DESIGN.md: "each λ from the innovation components that block drives").
  /// HPhi = H Φ (m×n), P_plus = P⁺ of the previous epoch (n×n), groups are disjoint subsets of the n states.
  /// Group g's share of the predicted innovation covariance is M_g = (HΦ)_g P⁺_gg (HΦ)_gᵀ; it drives the
  /// innovation components i with (M_g)_ii ≥ 1 % of (S₀)_ii. On those components (whitened by that block of S₀)
  /// λ_g = tr(S₀⁻¹ (V − HQHᵀ − βR − (M − M_g))) / tr(S₀⁻¹ M_g): the factor that makes the group's share explain
  /// what the rest of the model does not. A group that drives no component gets 1.
  /// Mode Single returns the single λ (from M = HΦ P⁺ ΦᵀHᵀ) for every group; Off returns ones. V is tracked once.
  Eigen::VectorXd update_groups(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0, const Eigen::MatrixXd& HQHt,
                                const Eigen::MatrixXd& R, const Eigen::MatrixXd& HPhi, const Eigen::MatrixXd& P_plus,
                                const std::vector<FadingGroup>& groups, double weight = 1.0);

  void reset() { initialized_ = false; }
  const Eigen::MatrixXd& innovation_covariance() const { return V_; }
  const FadingOptions& options() const { return options_; }

 private:
  void track(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0, double weight);
  double ratio(const Eigen::MatrixXd& S0, const Eigen::MatrixXd& N, const Eigen::MatrixXd& M) const;

  FadingOptions options_;
  Eigen::MatrixXd V_;
  bool initialized_ = false;
};

/// Scales a covariance A (n×n) by per-group factors: A_ij ← √(λ_g(i) λ_g(j)) A_ij (states outside every group: 1).
void apply_group_fading(Eigen::MatrixXd& A, const std::vector<FadingGroup>& groups, const Eigen::VectorXd& lambdas);

}  // namespace vinav

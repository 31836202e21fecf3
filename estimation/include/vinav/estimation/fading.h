// Adaptive fading factor λ of the AFEKF, computed once per measurement epoch (DESIGN.md "AFEKF, precisely").
// Shared by the visual-inertial filter and the 2-D EKF-SLAM so both use one implementation.
#pragma once

#include <Eigen/Core>
#include <string>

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

/// Keeps V across epochs and returns λ for one epoch (or for one block of innovation components).
class FadingEstimator {
 public:
  explicit FadingEstimator(FadingOptions options = {}) : options_(options) {}
  /// nu: innovation; S0 = H P⁻ Hᵀ + R before fading; HQHt = H Q_acc Hᵀ; R; M = H Φ P⁺ Φᵀ Hᵀ.
  /// weight in (0, 1] down-weights an epoch's contribution to V (Huber-weighted epochs).
  /// Returns λ in [1, lambda_max] (1 when mode is Off; V is still tracked).
  double update(const Eigen::VectorXd& nu, const Eigen::MatrixXd& S0, const Eigen::MatrixXd& HQHt,
                const Eigen::MatrixXd& R, const Eigen::MatrixXd& M, double weight = 1.0);
  void reset() { initialized_ = false; }
  const Eigen::MatrixXd& innovation_covariance() const { return V_; }
  const FadingOptions& options() const { return options_; }

 private:
  FadingOptions options_;
  Eigen::MatrixXd V_;
  bool initialized_ = false;
};

}  // namespace vinav

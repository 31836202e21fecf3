// The factors of the graph as Ceres cost functions, each residual whitened by its square-root information.
//
// Residuals, in the vinav convention (z = h(x) ⊞ n, n ~ N(0, Σ); r = S·n with SᵀS = Σ⁻¹):
//   IMU (i, j, g):     [R_iᵀ(p_j − p_i − v_i T − ½gT²) − Δp(b_i);  R_iᵀ(v_j − v_i − gT) − Δv(b_i);
//                       Log(ΔR(b_i)ᵀ R_iᵀ R_j)],   Σ = the preintegration's 9×9 covariance
//   bias (i, j):       [b_g,j − f_g b_g,i;  b_a,j − f_a b_a,i]: random walk f = 1, Σ = diag(σ_gw², σ_aw²)·T;
//                      first-order Gauss-Markov (the IMU config's τ > 0, the filter's model) f = e^{−T/τ},
//                      Σ = σ_ss²(1 − e^{−2T/τ}) per axis, σ_ss² = σ_w² τ/2 (ProcessNoise::bias_decay, bias_variance)
//   linear prior (k):  A·(x̄ ⊟ x) + b  (15; x̄ ⊟ x = NavState::boxminus; A = Σ^{-½} for a Gaussian prior)
//   absolute pose (k): [p_z − p;  Log(Rᵀ R_z)]  for a measured T_w_b (fixes, or VO in the paper's absolute mode)
//   relative pose:     [p_z − R_iᵀ(p_j − p_i);  Log((R_iᵀR_j)ᵀ R_z)]  for a measured T_bi_bj (VO between keyframes)
//   time-offset prior: (td − td₀) / σ_td
// With the camera-IMU offset td (t_imu = t_cam + td) as a variable (VINS-Fusion's online temporal calibration, here
// at the level of poses): a measurement attached to keyframe k at t_k = t_cam + td₀ applies at t_cam + td, where the
// body is, to first order in δ = td − td₀, at p_k + v_k δ with attitude R_k Exp(ω_k δ) (ω_k: the bias-corrected IMU
// rate at t_k, held constant). The time-offset pose factors use that shifted pose in the residuals above; they read
// the keyframes' velocities and the graph's td block.
// The pose factors take a Huber loss on the whitened residual (threshold in σ, 0 = none). Jacobians by Ceres'
// automatic differentiation, except the IMU factor's: closed form by default (ImuJacobians), autodiff on request.
#pragma once

#include <ceres/ceres.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "vinav/estimation/graph/keyframe.h"
#include "vinav/estimation/graph/preintegration.h"

namespace vinav {

/// One parameter block a factor reads: keyframe id (its index in the run) and which block; the graph's own blocks
/// (gravity vector, time offset td) have keyframe kGraphBlock.
constexpr std::int64_t kGraphBlock = -1;
struct FactorBlock {
  std::int64_t keyframe = 0;
  KeyframeBlock block = KeyframeBlock::Pose;
};

struct Factor {
  enum class Kind { Imu, Bias, Prior, AbsolutePose, RelativePose, TimeOffsetPrior };
  Kind kind = Kind::Prior;
  std::shared_ptr<ceres::CostFunction> cost;
  std::shared_ptr<ceres::LossFunction> loss;  ///< null: plain squared loss
  std::vector<FactorBlock> blocks;            ///< in the order the cost function takes them
  /// Lowest and highest keyframe id read (the graph's blocks aside; INT64_MAX / kGraphBlock when none).
  std::int64_t first_keyframe() const;
  std::int64_t last_keyframe() const;
};

/// S with SᵀS = Σ⁻¹ (upper triangular); throws std::invalid_argument when Σ is not positive definite.
Eigen::MatrixXd sqrt_information(const Eigen::MatrixXd& covariance);

/// How the IMU factor gets its Jacobians: written out (Analytic) or by Ceres' automatic differentiation of the same
/// residual (Autodiff). Equal to ~1e-12 (factor_graph_test); Analytic is the default because it is faster at the
/// same solution (graph_bench: BM_ImuFactorEvaluate, BM_BatchImuJacobians).
enum class ImuJacobians { Analytic, Autodiff };

/// Reads the graph's gravity vector as its last block (constant unless the graph estimates it).
Factor imu_factor(std::int64_t i, std::int64_t j, const ImuPreintegration& pre,
                  ImuJacobians jacobians = ImuJacobians::Analytic);
/// The bias process between keyframes i and j, dt_s apart, with the noise model's densities and τ (0: random walk).
Factor bias_factor(std::int64_t i, std::int64_t j, double dt_s, const ProcessNoise& noise);
/// r = A (x̄ ⊟ x) + b; A is m × 15 (m ≤ 15); or, with td_bar, m × 16 over [x ⊟, td − td_bar] and the graph's td
/// block read last (a marginalisation prior of a window that estimates td).
Factor linear_prior_factor(std::int64_t k, const NavState& x_bar, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                           std::optional<double> td_bar = std::nullopt);
Factor gaussian_prior_factor(std::int64_t k, const NavState& mean, const Mat15& covariance);
Factor absolute_pose_factor(std::int64_t k, const Pose& T_w_b, const Mat6& covariance, double huber_sigma);
Factor relative_pose_factor(std::int64_t i, std::int64_t j, const Pose& T_bi_bj, const Mat6& covariance,
                            double huber_sigma);
/// The pose factors with td as a variable (see the header text): the keyframe(s) were placed at t_cam + td0, omega
/// is the bias-corrected IMU rate at each keyframe. Blocks: pose, velocity (of i, then of j), td.
Factor absolute_pose_td_factor(std::int64_t k, const Pose& T_w_b, const Mat6& covariance, double huber_sigma,
                               double td0, const Vec3& omega_k);
Factor relative_pose_td_factor(std::int64_t i, std::int64_t j, const Pose& T_bi_bj, const Mat6& covariance,
                               double huber_sigma, double td0, const Vec3& omega_i, const Vec3& omega_j);
/// N(td0, σ²) on the graph's td block.
Factor time_offset_prior_factor(double td0, double sigma_s);

/// Evaluates a factor at the keyframes' values: the (robustly weighted) residual and its Jacobian with respect to
/// the vinav error states of the keyframes it reads, columns 15 per keyframe in `keyframes` order, then, when `td`
/// is given, one column for the time offset (a variable at *td). `lookup` maps a keyframe id to the keyframe; the
/// gravity block (if read) is taken as constant at `gravity`.
struct LinearizedFactor {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
};
template <class Lookup>
LinearizedFactor linearize(const Factor& f, const std::vector<std::int64_t>& keyframes, Lookup lookup,
                           const double* gravity = nullptr, const double* td = nullptr);
LinearizedFactor linearize_blocks(const Factor& f, const std::vector<const GraphKeyframe*>& block_keyframes,
                                  const std::vector<int>& block_columns, int columns, const double* gravity,
                                  const double* td);

template <class Lookup>
LinearizedFactor linearize(const Factor& f, const std::vector<std::int64_t>& keyframes, Lookup lookup,
                           const double* gravity, const double* td) {
  std::vector<const GraphKeyframe*> kf;
  std::vector<int> col;
  const int td_column = td ? static_cast<int>(keyframes.size()) * kErrorDim : -1;
  for (const FactorBlock& b : f.blocks) {
    if (b.keyframe == kGraphBlock) {
      kf.push_back(nullptr);
      col.push_back(b.block == KeyframeBlock::TimeOffset ? td_column : -1);
      continue;
    }
    kf.push_back(&lookup(b.keyframe));
    int c = -1;
    for (size_t n = 0; n < keyframes.size(); ++n)
      if (keyframes[n] == b.keyframe) c = static_cast<int>(n) * kErrorDim;
    col.push_back(c);
  }
  return linearize_blocks(f, kf, col, static_cast<int>(keyframes.size()) * kErrorDim + (td ? 1 : 0), gravity, td);
}

}  // namespace vinav

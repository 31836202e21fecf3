// The filter against the smoothers of its own run folder (`vinav compare`): fused.tum minus batch.tum (and
// window_lag.tum) over time, and the filter's NEES with respect to the batch solution.
//
// NEES: at each epoch both tables hold (filter_covariance.csv, batch_covariance.csv, the same stamp ± 1 ms),
// e = x_f ⊟ x_s in the vinav error state and C = P_f − P_s. Why that covariance: a smoother that uses the filter's
// information and more (the RTS smoother exactly; the batch, same model and data, to first order) has an error
// x_s − x uncorrelated with its correction x_f − x_s, so P_f = cov(x_f − x_s) + P_s. With a correct model,
// e ~ N(0, C) and eᵀC⁻¹e ~ χ²(dof): a consistency check of the filter without ground truth. Where the later data
// hardly moved the estimate, C is near zero and only linearisation differences (not in C) remain — the last epoch,
// where x_f = x_s in theory: epochs whose C has, in some direction, less than min_fraction of the filter's variance
// (the smallest eigenvalue of P_f^-½ C P_f^-½ over the block's states) are left out of that block and counted. The mean's band assumes independent epochs
// (they are not: consecutive corrections are correlated), the per-epoch band does not. The informed-subspace NEES
// (SubspaceNees) keeps every epoch, each restricted to the directions that C informs.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace vinav {

/// fused.tum minus one smoother's trajectory at the stamps both have (IMU rate).
struct FilterDifference {
  std::string smoother;              ///< e.g. "batch.tum"
  int samples = 0;
  double pos_rmse = 0, pos_max = 0;  ///< |p_f − p_s|, metres
  double att_rmse_deg = 0, att_max_deg = 0;  ///< rotation angle of R_sᵀ R_f
  std::vector<Eigen::Vector3d> series;       ///< (t − t0 in s, |dp| in m, angle in deg) per sample, for plots
};

struct NeesBlock {
  std::string name;       ///< "pose [dp, dtheta]", ...
  int dof = 0;
  int used = 0;           ///< epochs with a well-conditioned C for this block
  double mean = 0;        ///< mean NEES over the epochs used
  double mean_lo = 0, mean_hi = 0;  ///< 95 % band of the mean of `used` independent χ²(dof)
  double lo = 0, hi = 0;            ///< 95 % band of one epoch's χ²(dof)
  double inside = 0;                ///< fraction of the epochs inside [lo, hi]
};

/// The block of NEES values (one per epoch) of dimension dof: mean, bands, share inside the per-epoch band.
NeesBlock nees_block(const std::string& name, int dof, const std::vector<double>& values);

/// The NEES of one block restricted at each epoch to its informed subspace: the eigenvectors of W = P_f^-½ C P_f^-½
/// (C = P_f − P_s) whose eigenvalue, C's share of the filter's variance in that direction, is at least min_fraction.
/// With z = P_f^-½ e ~ N(0, W) its components along W's eigenvectors are independent with variances λ_k, so the sum of
/// c_k² / λ_k over the kept ones is χ²(d) for d kept directions: the choice reads the covariances only, never e. The
/// epochs are pooled as Σ NEES / Σ d against χ²(Σ d) / Σ d (independent epochs assumed, as for the mean).
struct SubspaceNees {
  std::string name;
  int dof = 0;                 ///< the block's dimension
  int epochs = 0;              ///< epochs with at least one direction kept
  int dof_kept = 0;            ///< Σ d over those epochs
  double per_dof = 0;          ///< Σ NEES / Σ d
  double per_dof_lo = 0, per_dof_hi = 0;  ///< 95 % band of that for Σ d independent unit χ²
  double inside = 0;           ///< share of the epochs whose NEES lies in its own χ²(d) 95 % band
  /// Directions dropped, counted by the error-state component that dominates each (in units of the filter's σ),
  /// e.g. {"dtheta_z", 40}; in the order of the state.
  std::vector<std::pair<std::string, int>> dropped;
};

struct FilterNees {
  bool available = false;
  std::string note;            ///< why not available, or what was left out
  int matched = 0, used = 0;   ///< epochs in both tables; those with a well-conditioned C for the pose
  double min_fraction = 0.01;
  std::vector<NeesBlock> blocks;            ///< pose 6-D, position 3-D, attitude 3-D, full 15-D
  std::vector<SubspaceNees> subspace;       ///< the same blocks over every epoch, each in its informed subspace
  std::vector<Eigen::Vector2d> pose_series;  ///< (t − t0 in s, pose NEES) per epoch used
  /// The batch table used: batch_filter_data_covariance.csv (the batch over the filter's own data, as P_f − P_s
  /// assumes) when the folder has it, else batch_covariance.csv.
  std::string batch_table;
  /// Non-empty when the batch table is batch_covariance.csv and the filter and the batch did not weigh the same
  /// measurements alike (robust_data_note).
  std::string data_note;
};

/// What P_f − P_s assumes and a run may break: the same data in both estimators. From summary.json's
/// fusion.counts (the filter's rejected and Huber-weighted epochs, by its NIS) and fusion.graph.huber_probability
/// (the graph's own Huber loss on its residuals): a sentence saying how their data differed, or empty when the filter
/// applied every epoch as is and the graph had no loss (or the summary does not say).
std::string robust_data_note(const nlohmann::json& summary);

/// The differences of fused.tum against batch.tum and window_lag.tum, for those the folder has (empty otherwise).
/// t0: the stamp the series count from.
std::vector<FilterDifference> filter_differences(const std::filesystem::path& run, std::int64_t t0_ns);
/// The NEES of the filter against the batch (batch_filter_data_covariance.csv if the folder has it, else
/// batch_covariance.csv); available = false (with a note) when a table is missing.
FilterNees filter_nees_against_batch(const std::filesystem::path& run, std::int64_t t0_ns, double min_fraction = 0.01);

}  // namespace vinav

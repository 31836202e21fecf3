// Least-squares rigid and similarity fits of corresponding point sets (weighted Umeyama), and the nearest rotation.
// The one implementation behind RANSAC's model fits, the ATE alignment and the simulator's IMU frame fits.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace vinav {

/// dst = scale · R · src + t.
struct SimilarityTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return scale * (R * x) + t; }
};

struct RigidFitResult {
  bool ok = false;
  std::string reason;                   ///< why not ok: sizes, too few points, non-finite input, degenerate geometry
  SimilarityTransform transform;
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();  ///< of the weighted cross-covariance, largest first
};

/// The transform minimising Σ wᵢ |dstᵢ − (s·R·srcᵢ + t)|² (weights empty = all 1; s = 1 unless estimate_scale):
/// Umeyama (IEEE PAMI 1991), reflection-safe (det R = +1). This is also evaluate_ate.py's align(): R from the SVD of
/// Σ dst_c·src_cᵀ with the sign of the last singular direction fixed by the determinant. Needs ≥ 3 points that do
/// not all lie on one line (second singular value ≥ 1e-12 × the first).
RigidFitResult fit_similarity(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                              bool estimate_scale, const std::vector<double>& weights = {});

/// "" when src/dst (and weights, if any) are usable for a fit of at least min_points pairs; otherwise why not
/// (sizes differ, too few points, non-finite coordinates, negative or non-finite weights).
std::string check_point_pairs(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                              const std::vector<double>& weights, size_t min_points);

/// The rotation nearest to M in the Frobenius norm (U·diag(1, 1, det(U·Vᵀ))·Vᵀ of its SVD).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M);

}  // namespace vinav

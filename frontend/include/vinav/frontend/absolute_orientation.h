// Absolute orientation: the similarity (or rigid) transform dst = s·R·src + t between matched 3-D point sets.
//
// Three methods, selectable:
//   - ClosedForm (default): Umeyama's SVD solution (IEEE PAMI 1991), weighted, reflection-safe, optional scale.
//   - PaperAdjustment: the paper's angle-parametrised similarity adjustment (Gao et al. 2019, eqs. 10-13):
//     iterative least squares over the rotation angles (Φ, Ω, K), the scale λ and the translation ΔX, started
//     from the FourPoint solution. The angles are corrections on top of a base rotation that is updated after
//     every iteration (R = R(Φ,Ω,K)·R_base), so the adjustment stays far from the Φ-Ω-K gimbal lock (Ω = ±90°)
//     whatever the true rotation; at convergence the angle corrections are zero.
//   - FourPoint: the paper's initial-value step alone: four far-apart points, each averaged with its nearest
//     neighbours (the same indices in both sets) to damp noise, then rotation from a triad, scale from the spread
//     and translation from the centroids.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vinav/sensors/rigid_fit.h"

namespace vinav {

enum class AbsoluteOrientationMethod { ClosedForm, PaperAdjustment, FourPoint };

/// "closed_form" | "paper" | "four_point"; false for an unknown name.
bool parse_absolute_orientation_method(const std::string& name, AbsoluteOrientationMethod* method);
const char* to_string(AbsoluteOrientationMethod method);
/// The methods' names, from the one table the parser and to_string use.
std::vector<std::string> absolute_orientation_method_names();

struct AbsoluteOrientationOptions {
  AbsoluteOrientationMethod method = AbsoluteOrientationMethod::ClosedForm;  ///< which solver
  bool estimate_scale = false;   ///< false: rigid (scale fixed to 1); true: similarity
  int max_iterations = 30;       ///< PaperAdjustment: Gauss-Newton iterations at most
  double tolerance = 1e-13;      ///< PaperAdjustment: stop when the largest correction (rad, relative, m) is below
  int neighbourhood = 3;         ///< FourPoint: neighbours averaged with each far-apart point (0 = none)
  double degenerate_ratio = 1e-6;///< point sets whose 2nd spread direction is below this fraction of the 1st are collinear
  bool IsValid(std::string* error) const;
};

struct AbsoluteOrientationResult {
  bool ok = false;
  std::string reason;           ///< why not ok: too few points, collinear points, non-finite input, no convergence
  SimilarityTransform transform;
  int iterations = 0;           ///< PaperAdjustment iterations used (0 otherwise)
  double rmse = 0.0;            ///< RMS of |dst - T(src)| over the points (m)
};

/// Weighted Umeyama (weights empty = all 1; the kernel's fit_similarity) with the fit's RMSE. Needs >= 3
/// non-collinear points.
AbsoluteOrientationResult umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                                  bool estimate_scale, const std::vector<double>& weights = {});

/// The paper's four-far-apart-points initial solution (with neighbourhood averaging).
AbsoluteOrientationResult four_point_initial(const std::vector<Eigen::Vector3d>& src,
                                             const std::vector<Eigen::Vector3d>& dst,
                                             const AbsoluteOrientationOptions& options = {});

/// The paper's iterative similarity adjustment over (Φ, Ω, K, λ, ΔX), from `initial`.
AbsoluteOrientationResult paper_similarity_adjustment(const std::vector<Eigen::Vector3d>& src,
                                                      const std::vector<Eigen::Vector3d>& dst,
                                                      const SimilarityTransform& initial,
                                                      const AbsoluteOrientationOptions& options = {},
                                                      const std::vector<double>& weights = {});

/// Dispatches on options.method (PaperAdjustment starts from four_point_initial).
AbsoluteOrientationResult estimate_absolute_orientation(const std::vector<Eigen::Vector3d>& src,
                                                        const std::vector<Eigen::Vector3d>& dst,
                                                        const AbsoluteOrientationOptions& options = {},
                                                        const std::vector<double>& weights = {});

/// Photogrammetric rotation R(Φ, Ω, K) = R_y(Φ) · R_x(Ω) · R_z(K).
Eigen::Matrix3d rotation_phi_omega_kappa(double phi, double omega, double kappa);

/// True when the points are (numerically) collinear or fewer than 3: their second principal spread is below
/// ratio times the first.
bool points_collinear(const std::vector<Eigen::Vector3d>& points, double ratio = 1e-6);

}  // namespace vinav

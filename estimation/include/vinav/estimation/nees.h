// NEES of an error-state vector (or some of its components) against a covariance, and the χ² band it is judged by:
// the one formula behind the Monte-Carlo consistency checks and `vinav compare`'s filter-against-batch NEES.
#pragma once

#include <Eigen/Cholesky>
#include <vector>

#include "vinav/estimation/chi2.h"
#include "vinav/estimation/sins.h"

namespace vinav {

/// The pose part of the error state, [δp, φ].
inline const std::vector<int>& pose_error_indices() {
  static const std::vector<int> idx = {kDp, kDp + 1, kDp + 2, kPhi, kPhi + 1, kPhi + 2};
  return idx;
}

/// eᵀP⁻¹e over the components idx of e (all 15 when idx is empty).
inline double nees(const Vec15& e, const Mat15& P, const std::vector<int>& idx = {}) {
  if (idx.empty()) return e.dot(P.ldlt().solve(e));
  const Eigen::VectorXd es = e(idx);
  return es.dot(Eigen::MatrixXd(P(idx, idx)).ldlt().solve(es));
}

/// The two-sided 95 % band of the mean of `samples` independent χ²(dof) values (samples = 1: one value's band).
struct Chi2Band {
  double lo = 0, hi = 0;
  bool contains(double x) const { return x >= lo && x <= hi; }
};
inline Chi2Band chi2_band_of_mean(int dof, int samples = 1) {
  return {chi2_quantile(0.025, static_cast<double>(dof) * samples) / samples,
          chi2_quantile(0.975, static_cast<double>(dof) * samples) / samples};
}

}  // namespace vinav

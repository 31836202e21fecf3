// The marginal covariance of every keyframe of a solved graph, in the vinav error state [δp, δv, φ, δb_g, δb_a].
//
// The information is the Gauss-Newton one at the current estimate, every factor linearised as the marginalisation
// does (linearize(): vinav error state, a robust loss by its IRLS weight). A batch over a run whose factors link only
// consecutive keyframes (IMU, bias walk, fixes, VO between neighbouring keyframes) has a block-tridiagonal
// information H with 15 × 15 blocks D_k (diagonal) and B_k (k, k+1); its inverse's diagonal blocks come from a
// forward-backward recursion in O(n·15³) — the RTS smoother's algebra on the information form:
//   forward   S_0 = D_0,  S_k = D_k − B_{k−1}ᵀ S_{k−1}⁻¹ B_{k−1}   (the information of x_k given the factors up to k)
//   backward  Σ_n = S_n⁻¹, Σ_k = S_k⁻¹ + G_k Σ_{k+1} G_kᵀ with G_k = S_k⁻¹ B_k.
// Dense inversion or ceres::Covariance would cost O(n²) memory or one sparse solve per column (thousands of
// keyframes). A graph that is not such a chain (a factor between non-consecutive keyframes, td or the gravity
// direction estimated: one variable read by all) is refused with a reason rather than approximated.
#pragma once

#include <string>
#include <vector>

#include "vinav/estimation/graph/factor_graph.h"

namespace vinav {

struct KeyframeCovariances {
  bool ok = false;
  std::string message;       ///< why not, when !ok
  std::vector<Mat15> P;      ///< one per keyframe, first_id() .. last_id()
};

KeyframeCovariances keyframe_marginal_covariances(const FactorGraph& graph);

}  // namespace vinav

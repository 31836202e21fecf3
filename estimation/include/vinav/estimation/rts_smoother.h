// Fixed-interval Rauch-Tung-Striebel smoother over a forward error-state filter run: the batch check of the filter.
//
// The forward filter (ErrorStateFilter with a transition log) records, at every point where it folds the
// accumulated transition into P (measurement epochs, rejected ones, coasting, zero-velocity updates), the
// transition Φ since the previous record, the prior (nominal x⁻, P⁻ including any fading) and the posterior
// (x⁺, P⁺). Backwards, with C_k = P⁺_k Φ_{k+1}ᵀ (P⁻_{k+1})⁻¹:
//   x^s_k = x⁺_k ⊞ C_k (x^s_{k+1} ⊟ x⁻_{k+1}),   P^s_k = P⁺_k + C_k (P^s_{k+1} − P⁻_{k+1}) C_kᵀ,
// the error-state form of the RTS recursion (⊞/⊟ of NavState). Between two records the IMU-rate trajectory is
// corrected by the smoothed errors at both ends: position by a cubic Hermite on (δp, δv), attitude linearly in φ.
// Stochastic clones (relative coupling) are not supported: their state is not in the 15-state log.
#pragma once

#include <vector>

#include "vinav/estimation/sins.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// One record of the forward run's transition log (see the header text).
struct TransitionRecord {
  Mat15 phi = Mat15::Identity();  ///< from the previous record's posterior to this prior
  NavState prior, posterior;
  Mat15 P_prior = Mat15::Zero(), P_posterior = Mat15::Zero();
};

struct SmoothedStates {
  std::vector<NavState> states;     ///< smoothed state at each record
  std::vector<Mat15> covariances;   ///< smoothed covariance at each record
};

/// The backward pass. records[0] is the start (its prior = posterior = the initial state, phi = identity).
/// Throws std::invalid_argument on an empty log or a prior covariance that is not positive definite.
SmoothedStates rts_smooth(const std::vector<TransitionRecord>& records);

/// The forward IMU-rate body trajectory with the smoothed corrections applied (same stamps). Poses before the first
/// record are left as they are; after the last one the correction is that of the last record (zero).
std::vector<StampedPose> smooth_trajectory(const std::vector<StampedPose>& forward,
                                           const std::vector<TransitionRecord>& records,
                                           const SmoothedStates& smoothed);

}  // namespace vinav

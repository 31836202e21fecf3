// Fixed-interval RTS smoother over the forward filter's transition log (see rts_smoother.h).
#include "vinav/estimation/rts_smoother.h"

#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>

namespace vinav {

SmoothedStates rts_smooth(const std::vector<TransitionRecord>& records) {
  if (records.empty()) throw std::invalid_argument("rts_smooth: empty transition log");
  const size_t n = records.size();
  SmoothedStates s;
  s.states.resize(n);
  s.covariances.resize(n);
  s.states[n - 1] = records[n - 1].posterior;
  s.covariances[n - 1] = records[n - 1].P_posterior;
  for (size_t k = n - 1; k-- > 0;) {
    const TransitionRecord& cur = records[k];
    const TransitionRecord& next = records[k + 1];
    const Eigen::LLT<Mat15> llt(next.P_prior);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument("rts_smooth: prior covariance of record " + std::to_string(k + 1) +
                                  " is not positive definite");
    // C = P⁺ Φᵀ (P⁻)⁻¹, computed as ((P⁻)⁻¹ Φ P⁺)ᵀ (P⁺ and P⁻ symmetric).
    const Mat15 C = llt.solve(next.phi * cur.P_posterior).transpose();
    const Vec15 d = next.prior.boxminus(s.states[k + 1]);
    s.states[k] = cur.posterior.boxplus(C * d);
    const Mat15 P = cur.P_posterior + C * (s.covariances[k + 1] - next.P_prior) * C.transpose();
    s.covariances[k] = 0.5 * (P + P.transpose());
  }
  return s;
}

std::vector<StampedPose> smooth_trajectory(const std::vector<StampedPose>& forward,
                                           const std::vector<TransitionRecord>& records,
                                           const SmoothedStates& smoothed) {
  std::vector<StampedPose> out = forward;
  if (records.empty()) return out;
  // The corrections at both ends of the interval [records[k], records[k + 1]) holding the pose, once per interval:
  // right after record k, and just before record k + 1.
  const size_t last = records.size() - 1;
  auto correction_after = [&](size_t i) { return records[i].posterior.boxminus(smoothed.states[i]); };
  auto correction_before = [&](size_t i) { return records[i].prior.boxminus(smoothed.states[i]); };
  size_t k = 0;
  Vec15 d0 = correction_after(0), d1 = last > 0 ? correction_before(1) : d0;
  for (StampedPose& pose : out) {
    if (pose.t < records.front().posterior.t) continue;
    while (k < last && records[k + 1].posterior.t <= pose.t) {
      ++k;
      d0 = correction_after(k);
      if (k < last) d1 = correction_before(k + 1);
    }
    if (k >= last) {
      pose.p += d0.segment<3>(kDp);
      pose.q = (pose.q * so3_exp(d0.segment<3>(kPhi))).normalized();
      continue;
    }
    const double T = (records[k + 1].posterior.t - records[k].posterior.t) * 1e-9;
    const double u = T > 0 ? (pose.t - records[k].posterior.t) * 1e-9 / T : 0.0;
    const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u, h01 = -2 * u * u * u + 3 * u * u,
                 h11 = u * u * u - u * u;
    const Vec3 dp = h00 * d0.segment<3>(kDp) + h10 * T * d0.segment<3>(kDv) + h01 * d1.segment<3>(kDp) +
                    h11 * T * d1.segment<3>(kDv);
    const Vec3 dphi = (1 - u) * d0.segment<3>(kPhi) + u * d1.segment<3>(kPhi);
    pose.p += dp;
    pose.q = (pose.q * so3_exp(dphi)).normalized();
  }
  return out;
}

}  // namespace vinav

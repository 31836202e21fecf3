// RTS smoother: the backward recursion against a hand computation, and the trajectory blending between records.
#include "vinav/estimation/rts_smoother.h"

#include <gtest/gtest.h>

namespace vinav {
namespace {

// Two records with Φ = I: start x0 (p = 0, P = I), then prior P⁻ = 2I and posterior p = (1, 0, 0), P⁺ = I.
// By hand: C = P⁺₀ Φᵀ (P⁻₁)⁻¹ = ½ I, x^s₀ = x₀ + C (x^s₁ − x⁻₁) = (½, 0, 0), P^s₀ = I + C (I − 2I) Cᵀ = ¾ I.
std::vector<TransitionRecord> two_records() {
  TransitionRecord r0, r1;
  r0.prior.t = r0.posterior.t = 0;
  r0.P_prior = r0.P_posterior = Mat15::Identity();
  r1.prior.t = r1.posterior.t = 1'000'000'000;
  r1.P_prior = 2.0 * Mat15::Identity();
  r1.posterior.p = Vec3(1, 0, 0);
  r1.P_posterior = Mat15::Identity();
  return {r0, r1};
}

TEST(RtsSmoother, BackwardRecursionMatchesTheHandComputation) {
  const auto records = two_records();
  const SmoothedStates s = rts_smooth(records);
  ASSERT_EQ(s.states.size(), 2u);
  EXPECT_TRUE(s.states[0].p.isApprox(Vec3(0.5, 0, 0)));
  EXPECT_TRUE(s.covariances[0].isApprox(0.75 * Mat15::Identity()));
  EXPECT_TRUE(s.states[1].p.isApprox(Vec3(1, 0, 0)));  // the last record is the forward posterior
  EXPECT_TRUE(s.covariances[1].isApprox(Mat15::Identity()));
}

TEST(RtsSmoother, TrajectoryBlendsTheCorrectionsBetweenRecords) {
  const auto records = two_records();
  const SmoothedStates s = rts_smooth(records);
  // Forward poses at 0, 0.5 s and 1 s (all at the origin, as the nominal state between the records).
  std::vector<StampedPose> fwd = {{0, Quat::Identity(), Vec3::Zero()},
                                  {500'000'000, Quat::Identity(), Vec3::Zero()},
                                  {1'000'000'000, Quat::Identity(), Vec3(1, 0, 0)}};
  const auto out = smooth_trajectory(fwd, records, s);
  EXPECT_NEAR(out[0].p.x(), 0.5, 1e-12);   // smoothed correction at record 0
  EXPECT_NEAR(out[1].p.x(), 0.75, 1e-12);  // Hermite midpoint of 0.5 and 1 (zero velocity corrections)
  EXPECT_NEAR(out[2].p.x(), 1.0, 1e-12);   // record 1's posterior: no correction
}

TEST(RtsSmoother, BadLogsAreErrors) {
  EXPECT_THROW(rts_smooth({}), std::invalid_argument);
  auto records = two_records();
  records[1].P_prior(3, 3) = -1.0;
  EXPECT_THROW(rts_smooth(records), std::invalid_argument);
}

}  // namespace
}  // namespace vinav

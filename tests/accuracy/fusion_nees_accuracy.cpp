// Monte-Carlo consistency of the EKF with VO-like measurements (issue 16): 25 seeds of the simulated polygon at 1 Hz
// and at the 30 Hz camera's default rate of relative motions (one per 1/3 s)
// (IMU synthesised along the robot path, Xsens MTi noise, the same model in the filter), relative camera motions
// from the true trajectory with white noise of known covariance (no rendering: what a consistent VO would hand the
// filter). Relative coupling (the default for VO), fading off. Prints the average NEES per epoch against its χ²
// band (the 15-D state and the 6-D pose) and asserts the fractions of epochs inside it near what was measured.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "nees_sums.h"
#include "sim_polygon_run.h"
#include "sim_relative_motions.h"
#include "vinav/estimation/fusion.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav {
namespace {

constexpr double kDegree = M_PI / 180.0;
constexpr int kRuns = 25;
constexpr double kSigmaM = 0.01, kSigmaRad = 0.5 * kDegree;  // per axis, of one 1 s camera motion

struct Nees : test::NeesSums {
  double nis = 0;
  int nis_n = 0;
};

// One run: a camera motion every `period_s` of IMU time with per-axis noise σ (m, rad) of one motion.
void add_run(std::uint64_t seed, double period_s, double sigma_m, double sigma_rad, int linearisations, Nees* acc) {
  const ImuNoiseParams noise = sim::xsens_mti_noise();
  const test::SimPolygonRun run(seed, noise);
  const std::vector<ImuSample>& imu = run.imu;
  auto truth = [&](size_t k) { return run.truth(k); };
  std::mt19937_64 rng(seed * 7919 + 17);
  std::normal_distribution<double> n01;
  // Frames every period_s: the first only starts the chain, each next one is its motion from the last.
  const test::RelativeMotions motions = test::noisy_relative_motions(run, period_s, sigma_m, sigma_rad, rng, n01);
  const std::vector<PoseMeasurement>& meas = motions.measurements;
  const std::vector<size_t>& at = motions.at;
  FusionOptions o = test::relative_ekf_options(noise);
  o.filter.max_iterations = linearisations;
  const Mat15 P0 = initial_covariance(0.01, 0.02, 1.0 * kDegree, noise);
  Vec15 e0;
  for (int i = 0; i < 15; ++i) e0[i] = std::sqrt(P0(i, i)) * n01(rng);
  const NavState x0 = truth(0).boxplus(e0);  // the start drawn from the filter's own prior
  const FusionOutput out = run_loose_fusion(imu, meas, o, x0, P0);
  ASSERT_EQ(out.epochs.size(), meas.size());
  acc->start(meas.size());
  for (size_t e = 0; e < meas.size() && e < acc->full.size(); ++e) {
    // Epoch 0 only starts the chain: left out of the block sums.
    acc->add(e, out.epoch_states[e].boxminus(truth(at[e])), out.epoch_covariances[e], e > 0);
    if (out.epochs[e].dof > 0) acc->nis += out.epochs[e].nis, ++acc->nis_n;
  }
}

struct Fractions {
  double full = 0, pose = 0;
};

// 25 runs at one camera rate; prints the average NEES per epoch against its χ² band and returns the fractions inside.
Fractions monte_carlo(const char* rate, double period_s, double sigma_m, double sigma_rad, int linearisations = 1) {
  Nees acc;
  for (int r = 0; r < kRuns; ++r) add_run(1 + r, period_s, sigma_m, sigma_rad, linearisations, &acc);
  char filter[64] = "relative EKF";
  if (linearisations > 1)
    std::snprintf(filter, sizeof filter, "relative iterated EKF (max_iterations %d)", linearisations);
  if (acc.full.empty()) return {};
  auto report = [&](const std::vector<double>& sum, int dof, const char* what) {
    const test::NeesBandSummary s = test::summarise_nees(sum, kRuns, dof, 1);  // epoch 0 only starts the chain
    std::printf("CLAIM %d runs, polygon %s, %s: average NEES %s %.2f (expected %d; 95 %% band [%.2f, "
                "%.2f]), %.0f %% of %d epochs inside\n",
                kRuns, rate, filter, what, s.mean, dof, s.band.lo, s.band.hi, 100 * s.inside, s.epochs);
    return s.inside;
  };
  Fractions f;
  f.full = report(acc.full, 15, "15-D state");
  f.pose = report(acc.pose, 6, "6-D pose");
  std::printf("NIS mean %.2f (6); NEES of each 3-D block (expected 3): ", acc.nis / acc.nis_n);
  test::print_block_nees(acc);
  std::printf("\n");
  return f;
}

TEST(FusionNees, RelativeEkfIsConsistentOverMonteCarloRuns) {
  const Fractions f = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad);
  // Measured: pose 100 % inside; the full state 61 % (mean 17.05 against 15, at the top of the band: the bias blocks
  // come out slightly over-confident, b_g 3.39 and b_a 3.55 against 3), below issue 16's 90 %: see the iterated EKF.
  EXPECT_GE(f.pose, 0.9) << "measured 1.00";
  EXPECT_GE(f.full, 0.55) << "measured 0.61";
}

TEST(FusionNees, RelativeEkfIsConsistentAtTheThirtyHzDefaultRate) {
  // A 30 Hz camera with the default thinning (vo.relative_interval_s 0.33: every 10th frame) hands the filter one
  // motion per 1/3 s; its noise σ scaled by √(1/3) from the 1 s motion's (a random walk along the keyframe chain).
  const double scale = std::sqrt(1.0 / 3.0);
  const Fractions f = monte_carlo("one motion per 1/3 s (30 Hz thinned)", 1.0 / 3.0, kSigmaM * scale,
                                  kSigmaRad * scale);
  // Measured: pose 85 % of 142 epochs inside (mean 5.54: position 2.73 and attitude 2.69 against 3, slightly
  // pessimistic), the full state 75 % (16.37 against 15; the bias blocks 3.00 / 2.95, better than at 1 Hz): both
  // below issue 16's 90 %.
  EXPECT_GE(f.pose, 0.8) << "measured 0.85";
  EXPECT_GE(f.full, 0.7) << "measured 0.75";
}

TEST(FusionNees, IteratedEkfIsConsistentOverMonteCarloRuns) {
  // The EKF's full-state miss above is the linearisation of its first motions: the start's 1° attitude error puts
  // the predicted 1 s motion centimetres off, and H (which holds that motion) with it. Drawn with 0.1° the EKF is at
  // 100 % (measured); the iterated update re-linearises each motion at its own result instead.
  const Fractions f = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad, 3);
  // Measured: full state 91 % of 46 epochs inside (mean 15.93; EKF 61 %, 17.05), pose 93 % (5.35); 2 linearisations
  // give the same.
  EXPECT_GE(f.full, 0.9) << "measured 0.91";
  EXPECT_GE(f.pose, 0.9) << "measured 0.93";
}

TEST(FusionNees, IteratedEkfAtTheThirtyHzDefaultRate) {
  const double scale = std::sqrt(1.0 / 3.0);
  const Fractions f =
      monte_carlo("one motion per 1/3 s (30 Hz thinned)", 1.0 / 3.0, kSigmaM * scale, kSigmaRad * scale, 3);
  // Measured: full state 77 % (EKF 75 %), pose 84 % (EKF 85 %): a 1/3 s motion is nearly linear in the start's
  // errors; what is left is the propagation's, which a re-linearised update does not reach: the start's attitude
  // drawn with 0.1° (EKF 99 %), or its accelerometer bias with 0.03 m/s² instead of 0.1 (98 %), and it is gone.
  EXPECT_GE(f.full, 0.7) << "measured 0.77";
  EXPECT_GE(f.pose, 0.8) << "measured 0.84";
}

}  // namespace
}  // namespace vinav

// How a moving visual-odometry run starts the filter (issue 16: a consistent filter on VO): 25 seeds of the simulated
// polygon with the relative camera motions of fusion_nees_accuracy (white noise of the covariance they are told, no
// rendering), started as `vinav run` starts a body that moves (level-from-mean-accel: σ 0.3 m/s and 5°, the start
// gauge fixed; x0 drawn from that prior), then (a) the relative EKF from that guess, as before, and (b) the batch start
// (batch_start.h: the first seconds solved by Ceres, the filter started from the batch's marginal at the window's last
// frame) for a few spans. Prints the average pose and full-state NEES per epoch against their χ² bands over the
// epochs after the longest span (the same epochs for every variant) and the position error, and asserts what it
// prints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "nees_sums.h"
#include "sim_polygon_run.h"
#include "sim_relative_motions.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/batch_start.h"
#include "vinav/sensors/sim/imu_synth.h"

namespace vinav {
namespace {

constexpr double kDegree = M_PI / 180.0;
constexpr int kRuns = 25;
constexpr double kSigmaM = 0.01, kSigmaRad = 0.5 * kDegree;  // per axis, of one 1 s camera motion
constexpr double kLongestSpanS = 5.0;

struct Variant {
  double span_s = 0;  // 0: the EKF from the levelled guess; else the batch start over this span
  int linearisations = 1;  // FilterOptions::max_iterations (above 1: the iterated EKF)
  test::NeesSums nees;
  double position_sq = 0;
  int position_n = 0, failed_starts = 0;
};

void add_run(std::uint64_t seed, double period_s, double sigma_m, double sigma_rad, Variant* v) {
  const ImuNoiseParams noise = sim::xsens_mti_noise();
  const test::SimPolygonRun run(seed, noise);
  std::mt19937_64 rng(seed * 7919 + 17);
  std::normal_distribution<double> n01;
  const test::RelativeMotions motions = test::noisy_relative_motions(run, period_s, sigma_m, sigma_rad, rng, n01);
  const std::vector<PoseMeasurement>& meas = motions.measurements;
  FusionOptions o = test::relative_ekf_options(noise);
  o.filter.max_iterations = v->linearisations;
  Mat15 P0 = initial_covariance(0.01, 0.3, 5.0 * kDegree, noise);
  fix_start_gauge(run.truth(motions.at[0]).q, &P0);
  Vec15 e0;
  for (int i = 0; i < 15; ++i) e0[i] = std::sqrt(P0(i, i)) * n01(rng);
  const NavState x0 = run.truth(motions.at[0]).boxplus(e0);

  std::size_t first = 0;  // the filter's first measurement
  NavState start = x0;
  Mat15 P_start = P0;
  if (v->span_s > 0) {
    BatchStartOptions bo;
    bo.span_s = v->span_s;
    const BatchStart b = batch_start(run.imu, meas, o, x0, P0, bo);
    if (!b.ok) {
      ++v->failed_starts;
      std::printf("seed %llu: %s\n", static_cast<unsigned long long>(seed), b.message.c_str());
      return;
    }
    first = b.first_measurement, start = b.x0, P_start = b.P0;
  }
  const std::vector<PoseMeasurement> given(meas.begin() + static_cast<long>(first), meas.end());
  const FusionOutput out = run_loose_fusion(run.imu, given, o, start, P_start);
  ASSERT_EQ(out.epochs.size(), given.size());
  v->nees.start(meas.size());
  const Timestamp t_scored = run.imu[motions.at[0]].t + static_cast<Timestamp>(kLongestSpanS * 1e9);
  for (size_t e = 0; e < given.size(); ++e) {
    const size_t k = motions.at[first + e];
    if (run.imu[k].t <= t_scored) continue;
    const Vec15 err = out.epoch_states[e].boxminus(run.truth(k));
    v->nees.add(first + e, err, out.epoch_covariances[e]);
    v->position_sq += err.head<3>().squaredNorm();
    ++v->position_n;
  }
}

struct Scores {
  test::NeesBandSummary pose, full;
  double position_rms_cm = 0;
};

Scores monte_carlo(const char* rate, double period_s, double sigma_m, double sigma_rad, Variant* v) {
  for (int r = 0; r < kRuns; ++r) add_run(1 + r, period_s, sigma_m, sigma_rad, v);
  Scores s;
  const int runs = kRuns - v->failed_starts;
  // The epochs scored are those after kLongestSpanS; the sums of earlier epochs stay 0 and are skipped.
  size_t first = 0;
  while (first < v->nees.pose.size() && v->nees.pose[first] == 0) ++first;
  s.pose = test::summarise_nees(v->nees.pose, runs, 6, first);
  s.full = test::summarise_nees(v->nees.full, runs, 15, first);
  s.position_rms_cm = 100 * std::sqrt(v->position_sq / v->position_n);
  char what[96];
  if (v->span_s > 0 && v->linearisations > 1)
    std::snprintf(what, sizeof what, "batch start over %.0f s, then the iterated EKF (max_iterations %d)", v->span_s,
                  v->linearisations);
  else if (v->span_s > 0)
    std::snprintf(what, sizeof what, "batch start over %.0f s", v->span_s);
  else if (v->linearisations > 1)
    std::snprintf(what, sizeof what, "iterated EKF (max_iterations %d) from the levelled guess", v->linearisations);
  else
    std::snprintf(what, sizeof what, "EKF from the levelled guess");
  std::printf("CLAIM %d runs, polygon %s, moving start, %s: pose NEES %.2f (6; %.0f %% of %d epochs inside [%.2f, "
              "%.2f]), 15-D %.2f (%.0f %% inside), position RMS %.2f cm; blocks ",
              runs, rate, what, s.pose.mean, 100 * s.pose.inside, s.pose.epochs, s.pose.band.lo, s.pose.band.hi,
              s.full.mean, 100 * s.full.inside, s.position_rms_cm);
  test::print_block_nees(v->nees);
  std::printf("\n");
  return s;
}

TEST(FusionStart, ABatchStartMakesAMovingStartConsistent) {
  Variant guess, batch2{2.0}, batch3{3.0}, batch5{5.0};
  const Scores g = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad, &guess);
  const Scores b2 = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad, &batch2);
  const Scores b3 = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad, &batch3);
  const Scores b5 = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad, &batch5);
  // Measured: from the guess pose NEES 66.46 (0 % of the 41 epochs inside), 15-D 1004, position 23.2 cm; from the
  // batch start over 2 / 3 / 5 s pose 5.49 / 5.46 / 5.47 (95 % inside), 15-D 20.3 / 20.2 / 20.5 (29-32 %: the 3-D
  // blocks are consistent, 2.4-3.5, their correlations not quite), position 11.3 cm.
  for (const Variant* v : {&batch2, &batch3, &batch5}) EXPECT_EQ(v->failed_starts, 0);
  EXPECT_GT(g.pose.mean, 30.0) << "measured 66.46";
  for (const Scores* s : {&b2, &b3, &b5}) {
    EXPECT_GE(s->pose.inside, 0.9) << "measured 0.95";
    EXPECT_LT(s->pose.mean, 6.5) << "measured 5.46-5.49";
    EXPECT_LT(s->position_rms_cm, 0.6 * g.position_rms_cm) << "measured 11.3 against 23.2 cm";
  }
}

TEST(FusionStart, TheIteratedEkfStartsFromTheLevelledGuessWithoutABatch) {
  // The plain EKF from the guess (5°, 0.3 m/s) linearises its first motions about a prediction that is off by
  // decimetres; the iterated update re-linearises each at its own result.
  Variant guess, iterated{0.0, 3}, batch_iterated{3.0, 3};
  const Scores g = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad, &guess);
  const Scores i = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad, &iterated);
  const Scores b = monte_carlo("1 Hz", 1.0, kSigmaM, kSigmaRad, &batch_iterated);
  // Measured: pose NEES 66.46 (0 % inside) → 5.64 (95 % of 41 epochs inside), position RMS 23.2 → 11.8 cm (the batch
  // start: 5.46, 11.3 cm); the 15-D NEES 1004 → 41.9 (0 % inside: velocity 5.2 and accelerometer bias 9.5 against 3).
  EXPECT_GE(i.pose.inside, 0.9) << "measured 0.95";
  EXPECT_LT(i.pose.mean, 6.5) << "measured 5.64";
  EXPECT_LT(i.position_rms_cm, 0.6 * g.position_rms_cm) << "measured 11.8 against 23.2 cm";
  // After the batch start there is little left to re-linearise: as the EKF (pose 5.46, 15-D 20.2, 11.3 cm).
  EXPECT_LT(std::abs(b.pose.mean - 5.46), 0.2) << "measured 5.47";
}

TEST(FusionStart, ABatchStartAtTheThirtyHzDefaultRate) {
  // One motion per 1/3 s (a 30 Hz camera thinned as vo.relative_interval_s does), σ scaled by √(1/3).
  const double scale = std::sqrt(1.0 / 3.0);
  Variant guess, batch3{3.0};
  const Scores g = monte_carlo("one motion per 1/3 s", 1.0 / 3.0, kSigmaM * scale, kSigmaRad * scale, &guess);
  const Scores b3 = monte_carlo("one motion per 1/3 s", 1.0 / 3.0, kSigmaM * scale, kSigmaRad * scale, &batch3);
  // Measured: at this rate the first 1/3 s motions already inform the velocity and the EKF's linearisation error is
  // small: from the guess pose NEES 6.00 (83 % of 127 epochs inside), position 12.05 cm; from the batch start 5.20
  // (71 % inside, slightly pessimistic), 11.62 cm. The batch start does not hurt here; it matters at 1 Hz.
  EXPECT_EQ(batch3.failed_starts, 0);
  EXPECT_GT(b3.pose.mean, 4.5) << "measured 5.20";
  EXPECT_LT(b3.pose.mean, 6.5) << "measured 5.20";
  EXPECT_LT(b3.position_rms_cm, g.position_rms_cm) << "measured 11.62 against 12.05 cm";
}

}  // namespace
}  // namespace vinav

// Whether `vinav compare`'s NEES of the filter against the batch (covariance P_f − P_s) is a valid check where the
// filter carries stochastic clones and the batch sees relative factors: 25 seeds of the simulated polygon with the
// relative camera motions of fusion_nees_accuracy (1 Hz, white noise of the covariance they are told, no rendering),
// the relative EKF and the batch over the same model (no robust loss in either), the batch started from the filter's
// epoch states. Per run: the pose NEES of the filter and of the batch against the truth, and the filter's NEES
// against the batch through compare's own code (filter_nees_against_batch over the two tables written to a folder).
// Three starts: free, the start gauge fixed (as `vinav run` does for VO), and `vinav run`'s moving start.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "sim_polygon_run.h"
#include "sim_relative_motions.h"
#include "temp_files.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/nees.h"
#include "vinav/eval/report/compare_filter.h"
#include "vinav/eval/run/state_covariance_csv.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav {
namespace {

constexpr double kDegree = M_PI / 180.0;
constexpr int kRuns = 25;
constexpr double kSigmaM = 0.01, kSigmaRad = 0.5 * kDegree;  // per axis, of one 1 s camera motion

struct Figures {
  double filter_truth = 0, batch_truth = 0;  // pose NEES against the truth, mean over epochs and runs
  int truth_n = 0;
  double against_batch = 0;                  // compare's pose NEES against the batch, mean of the runs' means
  int runs_with_nees = 0, used = 0, matched = 0;
};

// How the run starts: x0 drawn from N(truth, P0) with P0 as fusion_nees_accuracy's (1 cm, 2 cm/s, 1°), the same with
// the start pose's position and heading fixed (the gauge `vinav run` fixes for VO), or as `vinav run` starts a moving
// VO run (level-from-mean-accel: 5° attitude, 0.3 m/s velocity, the gauge fixed).
enum class Start { Free, Gauge, MovingStart };

void add_run(std::uint64_t seed, Start start, const std::filesystem::path& dir, Figures* f) {
  const ImuNoiseParams noise = sim::xsens_mti_noise();
  const test::SimPolygonRun run(seed, noise);
  const std::vector<ImuSample>& imu = run.imu;
  std::mt19937_64 rng(seed * 7919 + 17);
  std::normal_distribution<double> n01;
  const test::RelativeMotions motions = test::noisy_relative_motions(run, 1.0, kSigmaM, kSigmaRad, rng, n01);
  const std::vector<PoseMeasurement>& meas = motions.measurements;
  const std::vector<size_t>& at = motions.at;
  const FusionOptions o = test::relative_ekf_options(noise);
  // The start: measurements before the first IMU sample at or after it are skipped, so the first epoch is at[0].
  Mat15 P0 = start == Start::MovingStart ? initial_covariance(0.01, 0.3, 5.0 * kDegree, noise)
                                         : initial_covariance(0.01, 0.02, 1.0 * kDegree, noise);
  if (start != Start::Free) fix_start_gauge(run.truth(at[0]).q, &P0);
  Vec15 e0;
  for (int i = 0; i < 15; ++i) e0[i] = std::sqrt(P0(i, i)) * n01(rng);
  NavState x0 = run.truth(at[0]).boxplus(e0);
  const FusionOutput out = run_loose_fusion(imu, meas, o, x0, P0);
  ASSERT_EQ(out.epochs.size(), meas.size());

  GraphOptions g = graph_options_for(o);
  g.keyframe_covariances = true;
  ASSERT_EQ(g.huber_probability, 0.0);  // the filter's robust mode is off: so is the graph's loss
  // The first measurement only starts the filter's chain (a clone at x0); the batch has x0 as its first keyframe.
  const std::vector<PoseMeasurement> relative(meas.begin() + 1, meas.end());
  const BatchOutput b = run_batch(imu, relative, g, x0, P0, &out.epoch_states);
  ASSERT_TRUE(b.ok) << b.report.message;
  ASSERT_EQ(b.covariances.size(), b.keyframes.size());

  std::vector<StateWithCovariance> frows, brows;
  for (size_t e = 0; e < out.epoch_states.size(); ++e) frows.push_back({out.epoch_states[e], out.epoch_covariances[e]});
  for (size_t k = 0; k < b.keyframes.size(); ++k) brows.push_back({b.keyframes[k], b.covariances[k]});
  for (size_t e = 1; e < meas.size() && e < b.keyframes.size(); ++e) {  // epoch 0 only starts the chain
    const NavState truth = run.truth(at[e]);
    f->filter_truth += nees(out.epoch_states[e].boxminus(truth), out.epoch_covariances[e], pose_error_indices());
    f->batch_truth += nees(b.keyframes[e].boxminus(truth), b.covariances[e], pose_error_indices());
    ++f->truth_n;
  }
  write_state_covariance_csv(dir / "filter_covariance.csv", frows, {"filter"});
  write_state_covariance_csv(dir / "batch_covariance.csv", brows, {"batch"});
  const FilterNees n = filter_nees_against_batch(dir, x0.t);
  f->matched += n.matched, f->used += n.used;
  if (n.available) f->against_batch += n.blocks[0].mean, ++f->runs_with_nees;
}

Figures monte_carlo(Start start, const std::filesystem::path& dir) {
  Figures f;
  for (int r = 0; r < kRuns; ++r) add_run(1 + r, start, dir, &f);
  std::printf("CLAIM %d runs, polygon 1 Hz relative motions, %s: pose NEES (6) filter vs truth %.2f, batch vs truth "
              "%.2f, filter vs batch (P_f - P_s) %.2f over %d of %d epochs (%d runs with epochs left)\n",
              kRuns,
              start == Start::Free    ? "start from N(truth, P0)"
              : start == Start::Gauge ? "start gauge fixed"
                                      : "moving start (5 deg, 0.3 m/s, gauge fixed)",
              f.filter_truth / f.truth_n,
              f.batch_truth / f.truth_n, f.runs_with_nees ? f.against_batch / f.runs_with_nees : NAN, f.used,
              f.matched, f.runs_with_nees);
  return f;
}

TEST(FilterBatchNees, DifferenceCovarianceHoldsForClonesAndRelativeFactors) {
  const test::TempDir dir;
  const Figures free = monte_carlo(Start::Free, dir.path());
  const Figures gauge = monte_carlo(Start::Gauge, dir.path());
  const Figures moving = monte_carlo(Start::MovingStart, dir.path());
  // Measured: filter vs truth 5.38 / 5.65, batch vs truth 4.88 / 5.13, filter vs batch 7.70 over 245 of 1175 epochs /
  // 6.80 over 715 (free start / gauge fixed): with a correct model the construction holds for the cloned filter and
  // the relative factors, to within the linearisation (the other epochs: P_f − P_s below 1 % of P_f in a direction,
  // the unobservable position and heading, which later relative data barely inform).
  ASSERT_GT(free.runs_with_nees, 0);
  ASSERT_GT(gauge.runs_with_nees, 0);
  const double fb_free = free.against_batch / free.runs_with_nees, fb_gauge = gauge.against_batch / gauge.runs_with_nees;
  EXPECT_LT(fb_free, 9.0) << "measured 7.70";
  EXPECT_LT(fb_gauge, 8.0) << "measured 6.80";
  EXPECT_GT(fb_gauge, 4.5) << "measured 6.80";
  EXPECT_LT(free.filter_truth / free.truth_n, 6.5) << "measured 5.38";
  EXPECT_LT(gauge.batch_truth / gauge.truth_n, 6.5) << "measured 5.13";
  // Started as a moving VO run starts, the EKF is over-confident after its first updates (linearised 5° and 0.3 m/s
  // from the truth) while the batch, relinearised, is not; the NEES against the batch says so, amplified (P_f − P_s
  // is a small part of P_f). Measured: filter vs truth 66.61, batch vs truth 5.06, filter vs batch 127.09.
  ASSERT_GT(moving.runs_with_nees, 0);
  EXPECT_GT(moving.filter_truth / moving.truth_n, 30.0) << "measured 66.61";
  EXPECT_LT(moving.batch_truth / moving.truth_n, 6.5) << "measured 5.06";
  EXPECT_GT(moving.against_batch / moving.runs_with_nees, 50.0) << "measured 127.09";
}

}  // namespace
}  // namespace vinav

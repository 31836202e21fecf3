// The filter-against-smoothers table of graph_accuracy on simulated paths, where the truth (pose and biases) is exact:
// the paper's ellipse and polygon (the paths of `vinav simulate world --scenario`), IMU synthesised with the Xsens
// MTi densities and random-walk biases, 1 Hz pose fixes of 1 cm / 0.5° white noise, the start at the truth with zero
// biases. Forward EKF and its RTS smoother, the full batch and the sliding window (N = 10) with the same model; ATE of
// the IMU-rate positions against the truth (no alignment) and the bias errors at the fix epochs. Prints every
// figure; asserts the claims it prints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sim_polygon_run.h"
#include "state_errors.h"
#include "vinav/estimation/coupling.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/sliding_window.h"

namespace vinav {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kSigmaM = 0.01, kSigmaRad = 0.5 * kDeg;
constexpr int kSeeds = 3;

enum Estimator { kEkf, kRts, kBatch1Hz, kBatch20Hz, kWindowLag, kWindowNewest, kWindowCausal, kEstimators };
constexpr const char* kName[kEstimators] = {
    "forward EKF (200 Hz)",           "RTS smoother over the EKF",   "batch, keyframes at the fixes (1 Hz)",
    "batch, keyframes every 50 ms",   "window N=10, fixed lag",      "window N=10, newest at the fix epochs",
    "window N=10, newest propagated"};
// The estimators whose state at the fix epochs is compared for biases (the causal window row has none of its own).
constexpr bool kHasBiases[kEstimators] = {true, true, true, true, true, true, false};

struct RunFigures {
  double ate[kEstimators] = {};
  test::BiasErrors bias[kEstimators];
};

ImuNoiseParams noise_model() {
  ImuNoiseParams n = sim::xsens_mti_noise();
  n.gyro_bias_tau = n.accel_bias_tau = 0;  // random-walk biases (as when these figures were measured); filter and graph alike
  return n;
}

RunFigures run_one(const std::string& scenario, std::uint64_t seed) {
  const ImuNoiseParams noise = noise_model();
  const test::SimPolygonRun run(seed, noise, scenario);
  const std::vector<ImuSample>& imu = run.imu;
  std::vector<StateRecord> truth(imu.size());
  for (size_t k = 0; k < imu.size(); ++k) truth[k] = run.truth(k);  // the state's fields (NavState is a StateRecord)
  std::mt19937_64 rng(seed * 7919 + 11);
  std::normal_distribution<double> n01;
  std::vector<StampedPose> poses;
  std::vector<Timestamp> epochs;
  const size_t step = static_cast<size_t>(std::llround(run.synth.rate_hz));  // 1 Hz
  for (size_t k = step; k < imu.size(); k += step) {
    const Pose T = run.truth(k).pose().boxplus((Vec6() << kSigmaM * n01(rng), kSigmaM * n01(rng), kSigmaM * n01(rng),
                                                kSigmaRad * n01(rng), kSigmaRad * n01(rng), kSigmaRad * n01(rng))
                                                   .finished());
    poses.push_back({imu[k].t, T.q, T.p});
    epochs.push_back(imu[k].t);
  }
  const std::vector<PoseMeasurement> fixes = pose_fixes(poses, kSigmaM, kSigmaRad);
  NavState x0 = run.truth(0);
  x0.bg.setZero();  // the biases are unknown at the start: their prior is the noise model's initial σ
  x0.ba.setZero();
  const Mat15 P0 = initial_covariance(0.01, 0.02, 0.5 * kDeg, noise);

  FusionOptions fo;
  fo.filter.imu = noise;
  fo.coupling.world_is_filter_world = true;
  fo.smooth = true;
  const FusionOutput filt = run_loose_fusion(imu, fixes, fo, x0, P0);
  GraphOptions g = graph_options_for(fo);
  const BatchOutput b1 = run_batch(imu, fixes, g, x0, P0);
  g.keyframe_period_s = 0.05;
  const BatchOutput b20 = run_batch(imu, fixes, g, x0, P0);
  g.keyframe_period_s = 0;
  const WindowOutput w = run_window(imu, fixes, g, WindowOptions{}, x0, P0);
  EXPECT_TRUE(b1.ok && b20.ok && w.ok) << b1.report.message << " / " << b20.report.message << " / " << w.message;

  RunFigures f;
  const Timestamp t0 = x0.t, t1 = epochs.back();
  f.ate[kEkf] = test::ate_vs_states(filt.body, truth, t0, t1);
  f.ate[kRts] = test::ate_vs_states(filt.smoothed_body, truth, t0, t1);
  f.ate[kBatch1Hz] = test::ate_vs_states(b1.body, truth, t0, t1);
  f.ate[kBatch20Hz] = test::ate_vs_states(b20.body, truth, t0, t1);
  f.ate[kWindowLag] = test::ate_vs_states(w.body_lag, truth, t0, t1);
  f.ate[kWindowNewest] = test::ate_of_states(std::vector<NavState>(w.newest.begin() + 1, w.newest.end()), truth);
  f.ate[kWindowCausal] = test::ate_vs_states(w.body, truth, t0, t1);
  f.bias[kEkf] = test::bias_errors(filt.epoch_states, truth, epochs);
  f.bias[kRts] = test::bias_errors(filt.smoothed_epoch_states, truth, epochs);
  f.bias[kBatch1Hz] = test::bias_errors(b1.keyframes, truth, epochs);
  f.bias[kBatch20Hz] = test::bias_errors(b20.keyframes, truth, epochs);
  f.bias[kWindowLag] = test::bias_errors(w.lag, truth, epochs);
  f.bias[kWindowNewest] = test::bias_errors(w.newest, truth, epochs);
  return f;
}

// Means over the seeds of one scenario.
struct ScenarioFigures {
  double ate[kEstimators] = {}, bg[kEstimators] = {}, ba[kEstimators] = {};
};

// Claims on every run (measured on ellipse and polygon, seeds 1-3): the smoothers far below the filter, the batch on
// the RTS solution (within 0.009 cm), the fixed-lag window's biases between the batch's and the filter's.
void check_run(const std::string& scenario, int seed, const RunFigures& r) {
  const std::string where = scenario + " seed " + std::to_string(seed);
  EXPECT_LT(r.ate[kRts], 0.4 * r.ate[kEkf]) << where;
  EXPECT_LT(std::abs(r.ate[kBatch20Hz] - r.ate[kRts]), 1.5e-4) << where << ": batch " << 100 * r.ate[kBatch20Hz]
                                                                << " cm vs RTS " << 100 * r.ate[kRts] << " cm";
  EXPECT_LT(r.ate[kWindowNewest], r.ate[kEkf]) << where;
  EXPECT_LT(r.bias[kBatch20Hz].bg, 0.2 * r.bias[kEkf].bg) << where;
  EXPECT_LT(r.bias[kBatch20Hz].ba, 0.5 * r.bias[kEkf].ba) << where;
  EXPECT_GT(r.bias[kWindowLag].bg, r.bias[kBatch20Hz].bg) << where;
  EXPECT_LT(r.bias[kWindowLag].bg, r.bias[kEkf].bg) << where;
  for (int e = 0; e < kEstimators; ++e)
    if (kHasBiases[e]) EXPECT_GT(r.bias[e].n, 40) << where << ", " << kName[e] << ": epochs matched";
}

ScenarioFigures run_scenario(const std::string& scenario) {
  RunFigures r[kSeeds];
  for (int s = 0; s < kSeeds; ++s) {
    r[s] = run_one(scenario, 1 + s);
    check_run(scenario, 1 + s, r[s]);
  }
  ScenarioFigures m;
  std::printf("\n== simulated %s, Xsens MTi IMU 200 Hz, 1 Hz fixes 1 cm / 0.5 deg, seeds 1-%d ==\n", scenario.c_str(),
              kSeeds);
  std::printf("%-40s %-30s %-8s| %-27s %-7s| %-27s %s\n", "estimator", "ATE cm per seed", "mean",
              "gyro bias |e| mrad/s", "mean", "accel bias |e| m/s^2", "mean");
  for (int e = 0; e < kEstimators; ++e) {
    for (int s = 0; s < kSeeds; ++s) {
      m.ate[e] += r[s].ate[e] / kSeeds;
      m.bg[e] += r[s].bias[e].bg / kSeeds;
      m.ba[e] += r[s].bias[e].ba / kSeeds;
    }
    std::printf("%-40s %8.3f %8.3f %8.3f  %8.3f |", kName[e], 100 * r[0].ate[e], 100 * r[1].ate[e],
                100 * r[2].ate[e], 100 * m.ate[e]);
    if (kHasBiases[e])
      std::printf(" %7.3f %7.3f %7.3f  %7.3f | %7.4f %7.4f %7.4f  %7.4f (%d epochs)\n", 1e3 * r[0].bias[e].bg,
                  1e3 * r[1].bias[e].bg, 1e3 * r[2].bias[e].bg, 1e3 * m.bg[e], r[0].bias[e].ba, r[1].bias[e].ba,
                  r[2].bias[e].ba, m.ba[e], r[0].bias[e].n);
    else
      std::printf(" (the newest state's biases)\n");
  }
  return m;
}

TEST(GraphSimAccuracy, FilterAgainstSmoothersOnSimulatedPaths) {
  for (const char* scenario : {"ellipse", "polygon"}) {
    const ScenarioFigures m = run_scenario(scenario);
    std::printf("CLAIM %s, means of seeds: batch %.3f cm = RTS %.3f cm (<= 0.75), EKF %.3f cm; window fixed lag "
                "%.3f cm (<= 0.78), newest at the fixes %.3f cm (<= 1.55); batch bias errors %.3f mrad/s (<= 0.16), "
                "%.4f m/s^2 (<= 0.005)\n",
                scenario, 100 * m.ate[kBatch20Hz], 100 * m.ate[kRts], 100 * m.ate[kEkf], 100 * m.ate[kWindowLag],
                100 * m.ate[kWindowNewest], 1e3 * m.bg[kBatch20Hz], m.ba[kBatch20Hz]);
    // Measured: batch 0.662 / 0.703 cm, lag 0.675 / 0.728, newest 1.411 / 1.465 cm, gyro bias 0.069 / 0.125 mrad/s,
    // accel bias 0.0043 / 0.0034 m/s² (ellipse / polygon).
    EXPECT_LE(m.ate[kBatch20Hz], 0.0075) << scenario;
    EXPECT_LE(m.ate[kWindowLag], 0.0078) << scenario;
    EXPECT_LE(m.ate[kWindowNewest], 0.0155) << scenario;
    EXPECT_LE(m.bg[kBatch20Hz], 0.16e-3) << scenario;
    EXPECT_LE(m.ba[kBatch20Hz], 0.005) << scenario;
  }
}

}  // namespace
}  // namespace vinav

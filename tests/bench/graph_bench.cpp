// Graph smoother speed on a long simulated robot run (200 Hz IMU with noise, 1 Hz fixes of 1 cm / 0.5°):
// sliding-window update time for N = 5, 10, 20 at 1 Hz and 10 Hz keyframes (real-time factor = update time /
// keyframe period), and the full batch for 100, 1,000 and 10,000 keyframes (10 Hz keyframes; growth and peak RSS).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <random>

#include "vinav/estimation/coupling.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/sliding_window.h"
#include "vinav/sensors/gravity.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Run {
  std::vector<ImuSample> imu;
  std::vector<PoseMeasurement> fixes;  // 1 Hz, after the start
  NavState x0;
};

// A closed 4 m × 3 m loop driven for `seconds`, IMU at 200 Hz with the default noise, fixes drawn from the truth.
Run make_run(double seconds) {
  sim::RobotPathOptions po;
  po.closed = true;
  po.duration_s = seconds;
  const sim::RobotTrajectory tr({{0, 0}, {4, 0}, {4, 3}, {0, 3}}, po);
  ImuNoiseParams noise;
  sim::ImuSynthOptions so;
  so.rate_hz = 200;
  so.gravity_mps2 = kStandardGravity;
  so.initial_bias = false;
  Run r;
  r.imu = sim::synthesize_imu(tr, noise, so);
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  std::vector<StampedPose> poses;
  for (int s = 1; s < seconds; ++s) {
    const sim::KinematicState k = tr.Evaluate(s);
    poses.push_back({static_cast<Timestamp>(s) * 1'000'000'000LL,
                     k.q_w_b * so3_exp(0.5 * kDeg * Vec3(n01(rng), n01(rng), n01(rng))),
                     k.p_w + 0.01 * Vec3(n01(rng), n01(rng), n01(rng))});
  }
  r.fixes = pose_fixes(poses, 0.01, 0.5 * kDeg);
  const sim::KinematicState k0 = tr.Evaluate(0);
  r.x0.t = r.imu.front().t;
  r.x0.q = k0.q_w_b;
  r.x0.p = k0.p_w;
  r.x0.v = k0.v_w;
  return r;
}

GraphOptions options(double keyframe_period_s) {
  GraphOptions o;
  o.coupling.world_is_filter_world = true;
  o.keyframe_period_s = keyframe_period_s;
  return o;
}

Mat15 P0() { return initial_covariance(0.01, 0.02, 0.5 * kDeg, ImuNoiseParams{}); }

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

// One window update (new keyframe, its factors, solve, marginalisation), args: N, keyframes per second.
void BM_WindowUpdate(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const double period = 1.0 / static_cast<double>(state.range(1));
  static const Run run = make_run(300);
  GraphOptions o = options(period >= 1.0 ? 0.0 : period);
  WindowOptions w;
  w.size = N;
  const KeyframePlan plan = plan_keyframes(run.fixes, run.x0.t, run.imu.back().t, o);
  auto window = std::make_unique<SlidingWindow>(o, w, plan, run.x0, P0());
  for (int k = 0; k < N; ++k) window->step(run.imu);  // fill the window first
  for (auto _ : state) {
    if (!window->step(run.imu)) {
      state.PauseTiming();
      window = std::make_unique<SlidingWindow>(o, w, plan, run.x0, P0());
      for (int k = 0; k < N; ++k) window->step(run.imu);
      state.ResumeTiming();
      window->step(run.imu);
    }
  }
  // Real-time factor: CPU per update / keyframe period (kInvert of a rate: seconds per iteration / period).
  state.counters["rtf"] = benchmark::Counter(period, benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
  state.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_WindowUpdate)
    ->ArgsProduct({{5, 10, 20}, {1, 10}})
    ->ArgNames({"N", "kf_hz"})
    ->Unit(benchmark::kMillisecond);

// The whole batch: preintegration, problem, SPARSE_NORMAL_CHOLESKY solve, IMU-rate trajectory. Arg: keyframes.
void BM_Batch(benchmark::State& state) {
  const int keyframes = static_cast<int>(state.range(0));
  const Run run = make_run(keyframes * 0.1 + 1.0);
  const GraphOptions o = options(0.1);
  double solve = 0;
  int iterations = 0, n = 0;
  for (auto _ : state) {
    const BatchOutput out = run_batch(run.imu, run.fixes, o, run.x0, P0());
    if (!out.ok) state.SkipWithError(out.report.message.c_str());
    solve += out.report.seconds;
    iterations = out.report.iterations;
    n = out.counts.keyframes;
  }
  state.counters["keyframes"] = n;
  state.counters["solve_s"] = solve / static_cast<double>(state.iterations());
  state.counters["lm_iterations"] = iterations;
  state.counters["us_per_keyframe"] = 1e6 * solve / static_cast<double>(state.iterations()) / n;
  state.counters["peak_rss_MB"] = peak_rss_mb();
}
BENCHMARK(BM_Batch)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace vinav

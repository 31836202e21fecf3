// Back-end speed: mechanization + Φ/Q accumulation per IMU sample, one 6-D epoch (EKF vs AFEKF single/group),
// and the whole EuRoC V1_01 log with 1 Hz fixes (samples per second of CPU; real-time factor at 200 Hz).
#include <benchmark/benchmark.h>

#include <random>

#include "test_utils.h"
#include "vinav/estimation/coupling.h"
#include "vinav/estimation/fusion.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

constexpr Timestamp kStep = 5'000'000;

std::vector<ImuSample> synthetic_imu(int n) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n01;
  std::vector<ImuSample> s(n);
  for (int k = 0; k < n; ++k)
    s[k] = ImuSample{k * kStep, 0.3 * Vec3(n01(rng), n01(rng), n01(rng)),
                     Vec3(n01(rng), n01(rng), 9.81 + n01(rng))};
  return s;
}

Mat15 prior() { return initial_covariance(0.01, 0.05, 0.01, ImuNoiseParams{}); }

// One IMU sample: SINS step + Φ_i + Φ_acc and Q_acc accumulation (what runs at 200 Hz).
void BM_PropagateSample(benchmark::State& state) {
  const auto imu = synthetic_imu(4001);
  FilterOptions o;
  ErrorStateFilter f(o);
  f.initialize(NavState{}, prior(), imu[0]);
  size_t k = 1;
  for (auto _ : state) {
    f.propagate(imu[k]);
    if (++k == imu.size()) {
      state.PauseTiming();
      f.coast();  // keep Φ_acc bounded, as epochs do
      f.initialize(NavState{}, prior(), imu[0]);
      k = 1;
      state.ResumeTiming();
    }
  }
  state.counters["samples_per_s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PropagateSample);

// Mechanization alone (no covariance work), for the split.
void BM_MechanizationOnly(benchmark::State& state) {
  const auto imu = synthetic_imu(4001);
  Sins sins;
  NavState x;
  size_t k = 1;
  for (auto _ : state) {
    sins.step(x, imu[k - 1], imu[k]);
    benchmark::DoNotOptimize(x);
    if (++k == imu.size()) k = 1, x = NavState{};
  }
  state.counters["samples_per_s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MechanizationOnly);

// One 6-D absolute-pose epoch after 40 samples (5 Hz measurements): fading off / single / per-group.
void BM_UpdateEpoch(benchmark::State& state) {
  const auto imu = synthetic_imu(41);
  FilterOptions o;
  o.fading.mode = static_cast<FadingOptions::Mode>(state.range(0));
  ErrorStateFilter f(o);
  f.initialize(NavState{}, prior(), imu[0]);
  for (int k = 1; k < 41; ++k) f.propagate(imu[k]);
  const ErrorStateFilter base = f;
  const Pose z(so3_exp(Vec3(0.001, 0.002, -0.001)), f.state().p + Vec3(0.01, -0.01, 0.005));
  const Mat6 R = Mat6::Identity() * 1e-4;
  for (auto _ : state) {
    state.PauseTiming();
    f = base;
    state.ResumeTiming();
    const EpochReport r = f.update(absolute_pose_measurement(f.state(), f.error_dim(), z, R));
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(to_string(o.fading.mode));
}
BENCHMARK(BM_UpdateEpoch)->Arg(0)->Arg(1)->Arg(2);

// The whole EuRoC V1_01 log (29120 samples, 143 fixes), IMU-rate trajectory kept: fading off / single / group.
void BM_EurocFixesRun(benchmark::State& state) {
  static const auto imu = read_imu_csv(test::shared_data_path("euroc_v1_01_easy/imu0.csv")).samples;
  static const auto fixes =
      read_tum_trajectory(test::shared_data_path("euroc_v1_01_easy/fixes/fixes_1hz_seed1.tum")).poses;
  std::vector<PoseMeasurement> meas;
  for (size_t i = 1; i < fixes.size(); ++i) {
    PoseMeasurement m;
    m.t_ref = m.t_cur = fixes[i].t;
    m.q = fixes[i].q;
    m.p = fixes[i].p;
    m.cov = Mat6::Identity() * 1e-4;
    m.cov.bottomRightCorner<3, 3>() *= std::pow(0.5 * M_PI / 180 / 0.01, 2);
    meas.push_back(m);
  }
  FusionOptions o;
  o.coupling.world_is_filter_world = true;
  o.filter.gyro_noise_scale = 3;
  o.filter.accel_noise_scale = 10;
  o.filter.fading.mode = static_cast<FadingOptions::Mode>(state.range(0));
  NavState x0;
  x0.t = fixes[0].t;
  x0.q = fixes[0].q;
  x0.p = fixes[0].p;
  int samples = 0;
  for (auto _ : state) {
    const FusionOutput out = run_loose_fusion(imu, meas, o, x0, prior());
    samples += out.counts.imu_samples;
    benchmark::DoNotOptimize(out.body.data());
  }
  state.counters["samples_per_s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
  // Real-time factor: CPU seconds per second of data at 200 Hz = 200 / (samples per second).
  state.counters["rt_factor"] =
      benchmark::Counter(samples / 200.0, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(to_string(o.filter.fading.mode));
}
BENCHMARK(BM_EurocFixesRun)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vinav

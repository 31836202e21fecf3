// Online temporal calibration of the graph smoothers (issue 17, "time offset as a variable"): simulated polygon
// worlds whose IMU is stamped td = 15 ms after the camera (sim::synthesize_imu with td_s, what `vinav simulate world
// --td 0.015` writes; Xsens MTi noise with random-walk biases), pose fixes T_w_b on the camera clock with white noise:
// σ 1 cm / 0.5° per axis (what the EuRoC fix files have) at 30 Hz and 1 Hz, and 2 mm / 0.1° (motion-capture class)
// at 30 Hz. For each run the batch and the sliding window (N = 10) estimate td from td0 = 0; ATE (RMSE of the IMU-rate
// position against the truth, no alignment) with td estimated from 0, with the true td given, and with td = 0 given.
// Prints one table and asserts the claims it prints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "vinav/estimation/coupling.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/sliding_window.h"
#include "vinav/sensors/sim/imu_synth.h"
#include "vinav/sensors/sim/trajectory.h"

namespace vinav {
namespace {

constexpr double kTdTrue = 0.015;
constexpr double kDegree = M_PI / 180.0;

struct FixNoise {
  double sigma_m, sigma_rad;
};
constexpr FixNoise kEurocFixes{0.01, 0.5 * kDegree}, kMocapFixes{0.002, 0.1 * kDegree};

struct SimRun {
  std::vector<ImuSample> imu;
  std::vector<PoseMeasurement> fixes;
  sim::RobotTrajectory body;
  Timestamp td_ns;
  ImuNoiseParams noise;
  NavState x0;
  Mat15 P0;
  // The true body position at an IMU-clock stamp.
  Vec3 position(Timestamp t_imu) const { return body.Evaluate((t_imu - td_ns) * 1e-9).p_w; }
};

SimRun make_run(std::uint64_t seed, double camera_hz, const FixNoise& fn) {
  sim::RobotPathOptions po;
  po.closed = sim::paper_scenario_closed("polygon");
  po.jitter_seed = seed;
  SimRun r{{}, {}, sim::RobotTrajectory(sim::paper_waypoints("polygon"), po), 0, sim::xsens_mti_noise(), {}, {}};
  r.noise.gyro_bias_tau = r.noise.accel_bias_tau = 0;  // random-walk biases (as when these figures were measured)
  sim::ImuSynthOptions so;
  so.seed = seed;
  so.td_s = kTdTrue;
  r.td_ns = static_cast<Timestamp>(std::llround(kTdTrue * 1e9));
  r.imu = sim::synthesize_imu(r.body, r.noise, so);
  std::mt19937_64 rng(seed * 104729 + 3);
  std::normal_distribution<double> n01;
  std::vector<StampedPose> poses;  // camera clock = trajectory time
  for (int k = 1; k / camera_hz < r.body.duration() - 0.1; ++k) {
    const double t = k / camera_hz;
    const sim::KinematicState s = r.body.Evaluate(t);
    const Pose T = Pose(s.q_w_b, s.p_w).boxplus((Vec6() << fn.sigma_m * n01(rng), fn.sigma_m * n01(rng),
                                                  fn.sigma_m * n01(rng), fn.sigma_rad * n01(rng),
                                                  fn.sigma_rad * n01(rng), fn.sigma_rad * n01(rng))
                                                     .finished());
    poses.push_back({static_cast<Timestamp>(std::llround(t * 1e9)), T.q, T.p});
  }
  r.fixes = pose_fixes(poses, fn.sigma_m, fn.sigma_rad);
  // Start at the first IMU sample: the truth, zero biases; P0 from the IMU's initial bias σ.
  const sim::KinematicState s0 = r.body.Evaluate((r.imu.front().t - r.td_ns) * 1e-9);
  r.x0.t = r.imu.front().t;
  r.x0.q = s0.q_w_b, r.x0.p = s0.p_w, r.x0.v = s0.v_w;
  r.P0 = initial_covariance(0.01, 0.02, 0.5 * kDegree, r.noise);
  return r;
}

double ate_cm(const SimRun& r, const std::vector<StampedPose>& body) {
  double s = 0;
  for (const StampedPose& p : body) s += (p.p - r.position(p.t)).squaredNorm();
  return 100 * std::sqrt(s / body.size());
}

GraphOptions options(const SimRun& r, double td0, bool estimate) {
  GraphOptions o;
  o.imu = r.noise;
  o.coupling.world_is_filter_world = true;
  o.coupling.td_s = td0;
  o.estimate_td = estimate;
  return o;
}

struct Row {
  double td_batch = 0, sigma_batch = 0, td_window = 0, sigma_window = 0;
  double ate_est = 0, ate_true = 0, ate_zero = 0;              // batch
  double ate_est_w = 0, ate_true_w = 0, ate_zero_w = 0;        // window, fixed lag
};

Row run_case(std::uint64_t seed, double hz, const FixNoise& fn) {
  const SimRun r = make_run(seed, hz, fn);
  Row row;
  WindowOptions wo;
  auto batch = [&](double td0, bool est) {
    const BatchOutput b = run_batch(r.imu, r.fixes, options(r, td0, est), r.x0, r.P0);
    EXPECT_TRUE(b.ok) << b.report.message;
    return b;
  };
  auto window = [&](double td0, bool est) {
    const WindowOutput w = run_window(r.imu, r.fixes, options(r, td0, est), wo, r.x0, r.P0);
    EXPECT_TRUE(w.ok) << w.message;
    return w;
  };
  const BatchOutput be = batch(0.0, true), bt = batch(kTdTrue, false), bz = batch(0.0, false);
  row.td_batch = be.report.td_s, row.sigma_batch = be.report.td_sigma_s;
  row.ate_est = ate_cm(r, be.body), row.ate_true = ate_cm(r, bt.body), row.ate_zero = ate_cm(r, bz.body);
  const WindowOutput we = window(0.0, true), wt = window(kTdTrue, false), wz = window(0.0, false);
  row.td_window = we.td_s.empty() ? NAN : we.td_s.back(), row.sigma_window = we.td_sigma_s;
  row.ate_est_w = ate_cm(r, we.body_lag), row.ate_true_w = ate_cm(r, wt.body_lag), row.ate_zero_w = ate_cm(r, wz.body_lag);
  std::printf("%4.1f cm %3.1f° %2.0f Hz seed %llu | batch td %6.2f ± %.2f ms | window td %6.2f ± %.2f ms | batch ATE est %.3f, true td "
              "%.3f, td=0 %.3f cm | window-lag ATE est %.3f, true td %.3f, td=0 %.3f cm\n",
              100 * fn.sigma_m, fn.sigma_rad / kDegree, hz, static_cast<unsigned long long>(seed), 1e3 * row.td_batch, 1e3 * row.sigma_batch,
              1e3 * row.td_window, 1e3 * row.sigma_window, row.ate_est, row.ate_true, row.ate_zero, row.ate_est_w,
              row.ate_true_w, row.ate_zero_w);
  return row;
}

// |td − true| / σ of the batch and the window.
double worst_z(const Row& r) {
  return std::max(std::abs(r.td_batch - kTdTrue) / r.sigma_batch, std::abs(r.td_window - kTdTrue) / r.sigma_window);
}
double worst_error(const Row& r) { return std::max(std::abs(r.td_batch - kTdTrue), std::abs(r.td_window - kTdTrue)); }

TEST(GraphTimeOffset, RecoveredFromAWrongStartOnSimulatedWorlds) {
  std::printf("simulated polygon, IMU td = %.1f ms after the camera, pose fixes on the camera clock, start td0 = 0\n",
              1e3 * kTdTrue);
  double err_mocap = 0, err_euroc = 0, gap_batch = 0, gap_window = 0, z = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    for (const FixNoise* fn : {&kMocapFixes, &kEurocFixes}) {
      const Row r = run_case(seed, 30.0, *fn);
      double& err = fn == &kMocapFixes ? err_mocap : err_euroc;
      err = std::max(err, worst_error(r));
      gap_batch = std::max(gap_batch, r.ate_est - r.ate_true);
      gap_window = std::max(gap_window, r.ate_est_w - r.ate_true_w);
      z = std::max(z, worst_z(r));
      EXPECT_GT(r.ate_zero, r.ate_est) << "a wrong td not estimated must cost accuracy";
    }
    z = std::max(z, worst_z(run_case(seed, 1.0, kEurocFixes)));  // 1 Hz: little to say about td, consistent only
  }
  std::printf("CLAIM 30 Hz fixes 2 mm / 0.1°: td recovered to %.3f ms (worst of batch and window, seeds 1-3; bound "
              "1 ms); 1 cm / 0.5°: %.3f ms (not bounded: σ_td is 1.7 ms there)\n",
              1e3 * err_mocap, 1e3 * err_euroc);
  std::printf("CLAIM 30 Hz: ATE with td estimated from 0 minus ATE with the true td given, worst: batch %+.4f cm "
              "(bound 0.01), window fixed lag %+.4f cm (bound 0.05)\n",
              gap_batch, gap_window);
  std::printf("CLAIM every run: worst |td − true| / σ_td = %.2f (bound 3)\n", z);
  EXPECT_LT(err_mocap, 1e-3);
  EXPECT_LT(gap_batch, 0.01);
  EXPECT_LT(gap_window, 0.05);
  EXPECT_LT(z, 3.0);
}

}  // namespace
}  // namespace vinav

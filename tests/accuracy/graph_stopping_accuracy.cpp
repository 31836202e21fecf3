// Whether the batch's micrometre gap to the RTS smoother on EuRoC V1_01 (graph_accuracy: batch − RTS +0.3 / −1.8 /
// −5.4 µm) is the solver's stopping: the batch (keyframes every 50 ms, start from state_20hz at the first fix) solved
// with Ceres' default-like tolerances of GraphSolverOptions, with tolerances at machine precision and more
// iterations, and with 0 / 1 / 3 re-preintegration passes; ATE against state_20hz minus the RTS's, the RMS distance
// to the RTS trajectory, the cost and the CPU time of each against the default in the same process. And whether a
// longer window (N = 2 ... 40) moves its newest state at the fixes away from the forward EKF's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "euroc_test_utils.h"
#include "state_errors.h"
#include "vinav/estimation/fusion.h"
#include "vinav/estimation/graph/batch_smoother.h"
#include "vinav/estimation/graph/sliding_window.h"

namespace vinav {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Variant {
  const char* name;
  double tolerance;  // function, gradient and parameter tolerance (0: GraphSolverOptions' defaults)
  int max_iterations, passes;
};

// RMS of |p_a − p_b| over the samples both trajectories hold at the same stamp.
double rms_distance(const std::vector<StampedPose>& a, const std::vector<StampedPose>& b) {
  double s = 0;
  int n = 0;
  for (size_t i = 0, j = 0; i < a.size(); ++i) {
    while (j < b.size() && b[j].t < a[i].t) ++j;
    if (j < b.size() && b[j].t == a[i].t) s += (a[i].p - b[j].p).squaredNorm(), ++n;
  }
  return n ? std::sqrt(s / n) : NAN;
}

TEST(GraphStopping, BatchAgainstRtsUnderTighterStopping) {
  const test::EurocData& d = test::euroc_data();
  const Variant variants[] = {{"defaults (1e-10 / 1e-12 / 1e-10, 30 it), 1 pass", 0, 30, 1},
                              {"tolerances 1e-16, 200 it, 1 pass", 1e-16, 200, 1},
                              {"tolerances 1e-16, 200 it, 3 passes", 1e-16, 200, 3},
                              {"defaults, 0 passes", 0, 30, 0}};
  constexpr int kVariants = sizeof(variants) / sizeof(variants[0]);
  double cpu[kVariants] = {0}, gap_sum[kVariants] = {0}, distance_min = INFINITY, worst_change = 0;
  for (int s = 0; s < 3; ++s) {
    const auto meas = pose_fixes(d.fixes[s], 0.01, 0.5 * kDeg);
    FusionOptions fo = test::euroc_fix_options();
    fo.smooth = true;
    const FusionOutput filt = test::run_from_first_fix(d.imu, meas, &d.states, fo);
    const Timestamp t0 = d.fixes[s].front().t, t1 = d.fixes[s].back().t;
    const double rts = test::ate_vs_states(filt.smoothed_body, d.states, t0, t1);
    const NavState x0 = test::start_at_first_fix(meas, &d.states);
    const Mat15 P0 = initial_covariance(0.01, 0.02, 0.5 * kDeg, fo.filter.imu);
    const std::vector<PoseMeasurement> rest(meas.begin() + 1, meas.end());
    std::printf("seed %d: RTS ATE %.6f cm\n", s + 1, 100 * rts);
    double gap_default = 0;  // this seed's batch − RTS with the defaults
    for (int v = 0; v < kVariants; ++v) {
      GraphOptions g = graph_options_for(fo);
      g.keyframe_period_s = 0.05;
      g.repreintegration_passes = variants[v].passes;
      g.solver.max_iterations = variants[v].max_iterations;
      if (variants[v].tolerance > 0)
        g.solver.function_tolerance = g.solver.gradient_tolerance = g.solver.parameter_tolerance =
            variants[v].tolerance;
      const std::clock_t c0 = std::clock();
      const BatchOutput b = run_batch(d.imu, rest, g, x0, P0);
      const double seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      ASSERT_TRUE(b.ok) << b.report.message;
      cpu[v] += seconds;
      const double ate = test::ate_vs_states(b.body, d.states, t0, t1);
      gap_sum[v] += ate - rts;
      const double distance = rms_distance(b.body, filt.smoothed_body);
      distance_min = std::min(distance_min, distance);
      if (v == 0) gap_default = ate - rts;
      worst_change = std::max(worst_change, std::abs(ate - rts - gap_default));
      std::printf("  %-40s batch - RTS %+7.2f um, RMS |p_batch - p_RTS| %6.2f um, cost %.9g, %d it, %.2f s CPU (%s)\n",
                  variants[v].name, 1e6 * (ate - rts), 1e6 * distance,
                  b.report.final_cost, b.report.iterations, seconds, b.report.message.c_str());
    }
  }
  for (int v = 0; v < kVariants; ++v)
    std::printf("CLAIM %-40s mean batch - RTS %+7.2f um, CPU %.2f x the defaults'\n", variants[v].name,
                1e6 * gap_sum[v] / 3, cpu[v] / cpu[0]);
  // Measured: the gap moves by < 0.01 µm from the defaults to tolerances at machine precision (and with 0 or 3
  // passes), the cost agrees to 9 digits, while the batch's trajectory is 56-112 µm RMS from the RTS's: not the
  // stopping but a different estimate (the MAP over the preintegrated model against the RTS over the EKF's).
  EXPECT_LT(1e6 * worst_change, 0.1) << "measured < 0.01 um";
  EXPECT_GT(1e6 * distance_min, 20.0) << "measured 55.6 um";
  EXPECT_GT(cpu[1] / cpu[0], 1.3) << "measured 2.10";
}

// The window's newest state at the fix epochs against the forward EKF's posterior there (graph_accuracy: 1.59 cm,
// goal 1.55): whether relinearising the IMU factors over more keyframes moves the causal estimate.
TEST(GraphStopping, WindowNewestAtTheFixesAgainstTheFilter) {
  const test::EurocData& d = test::euroc_data();
  const int sizes[] = {2, 5, 10, 20, 40};
  double filter_sum = 0, window_sum[5] = {0};
  for (int s = 0; s < 3; ++s) {
    const auto meas = pose_fixes(d.fixes[s], 0.01, 0.5 * kDeg);
    const FusionOptions fo = test::euroc_fix_options();
    const FusionOutput filt = test::run_from_first_fix(d.imu, meas, &d.states, fo);
    const NavState x0 = test::start_at_first_fix(meas, &d.states);
    const Mat15 P0 = initial_covariance(0.01, 0.02, 0.5 * kDeg, fo.filter.imu);
    const std::vector<PoseMeasurement> rest(meas.begin() + 1, meas.end());
    const double f = test::ate_of_states(filt.epoch_states, d.states);
    filter_sum += f;
    std::printf("seed %d: EKF posterior at the fixes %.4f cm; window newest:", s + 1, 100 * f);
    for (int i = 0; i < 5; ++i) {
      WindowOptions w;
      w.size = sizes[i];
      const WindowOutput out = run_window(d.imu, rest, graph_options_for(fo), w, x0, P0);
      ASSERT_TRUE(out.ok) << out.message;
      const double a = test::ate_of_states(std::vector<NavState>(out.newest.begin() + 1, out.newest.end()), d.states);
      window_sum[i] += a;
      std::printf(" N=%d %.4f", sizes[i], 100 * a);
    }
    std::printf(" cm\n");
  }
  std::printf("CLAIM mean of seeds 1-3 at the fix epochs: EKF %.4f cm; window newest", 100 * filter_sum / 3);
  for (int i = 0; i < 5; ++i) std::printf(" N=%d %.4f", sizes[i], 100 * window_sum[i] / 3);
  std::printf(" cm\n");
  // Measured: EKF 1.5924 cm, the window 1.5921 cm for every N from 2 to 40: relinearising more keyframes moves the
  // causal estimate by < 1 µm here (the problem is close to linear), so 1.55 cm stays out of reach of both.
  EXPECT_LT(std::abs(window_sum[4] - window_sum[0]) / 3, 1e-5) << "measured < 1e-6 m";
  EXPECT_LT(std::abs(window_sum[2] - filter_sum) / 3, 5e-5) << "measured 3e-6 m";
  EXPECT_GT(window_sum[2] / 3, 0.0155) << "measured 1.5921 cm: the goal of 1.55 cm is missed";
}

}  // namespace
}  // namespace vinav

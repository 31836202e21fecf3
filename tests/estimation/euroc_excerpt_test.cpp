// The filter on 31 s of real EuRoC V1_01 data (tests/data/euroc_30s): converges to the state_20hz reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "euroc_test_utils.h"
#include "test_utils.h"
#include "vinav/estimation/fusion.h"
#include "vinav/sensors/imu_csv.h"
#include "vinav/sensors/state_csv.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

struct Excerpt {
  std::vector<ImuSample> imu;
  std::vector<PoseMeasurement> fixes;
  std::vector<StateRecord> states;
};

const Excerpt& excerpt() {
  static const Excerpt e = [] {
    Excerpt x;
    x.imu = read_imu_csv(test::data_path("euroc_30s/imu0.csv")).samples;
    x.states = read_state_csv(test::data_path("euroc_30s/state_20hz.csv"));
    x.fixes = pose_fixes(read_tum_trajectory(test::data_path("euroc_30s/fixes_1hz_seed1.tum")).poses, 0.01,
                         0.5 * M_PI / 180);
    return x;
  }();
  return e;
}

FusionOutput run(const FusionOptions& o, bool state_init) {
  const Excerpt& e = excerpt();
  return test::run_from_first_fix(e.imu, e.fixes, state_init ? &e.states : nullptr, o);
}

// RMS position error against state_20hz over rows after `after` (s from the first fix), no alignment.
double rms_error(const std::vector<StampedPose>& body, double after) {
  const Excerpt& e = excerpt();
  int rows = 0;
  const double rms = test::ate_vs_states(body, e.states, e.fixes.front().t_cur + static_cast<Timestamp>(after * 1e9),
                                         e.fixes.back().t_cur, &rows);
  EXPECT_GE(rows, 300);
  return rms;
}

TEST(EurocExcerpt, ConvergesFromTheFirstFixAlone) {
  const FusionOutput out = run(test::euroc_fix_options(), false);
  EXPECT_EQ(out.counts.imu_samples + 1, static_cast<int>(out.body.size()));
  EXPECT_EQ(out.counts.epochs, 30);
  EXPECT_EQ(out.counts.rejected, 0);
  // After 15 s the forward filter tracks the reference to a few centimetres (interpolating the fixes: ~4 cm).
  const double rms = rms_error(out.body, 15.0);
  EXPECT_LT(rms, 0.05) << rms;
  std::printf("excerpt: rms after 15 s %.4f m\n", rms);
  // The gyro bias is learnt from zero to within 2 mrad/s of the reference's.
  const auto ref = nearest_state(excerpt().states, out.epochs.back().t, 1'000'000);
  ASSERT_TRUE(ref.has_value());
  EXPECT_LT((out.epoch_states.back().bg - ref->bg).norm(), 2e-3)
      << out.epoch_states.back().bg.transpose() << " vs " << ref->bg.transpose();
  double nis = 0;
  for (size_t i = 10; i < out.epochs.size(); ++i) nis += out.epochs[i].nis / (out.epochs.size() - 10);
  EXPECT_GT(nis, 2.0);
  EXPECT_LT(nis, 15.0);
}

TEST(EurocExcerpt, FadingAndRelativeCouplingRunAndStayBounded) {
  for (auto mode : {FadingOptions::Mode::Single, FadingOptions::Mode::PerGroup}) {
    FusionOptions o = test::euroc_fix_options();
    o.filter.fading.mode = mode;
    const FusionOutput out = run(o, true);
    EXPECT_LT(rms_error(out.body, 5.0), 0.06) << to_string(mode);
  }
  FusionOptions o = test::euroc_fix_options();
  o.coupling.mode = CouplingOptions::Mode::Relative;
  const FusionOutput rel = run(o, true);
  EXPECT_EQ(rel.counts.coasting, 1);  // only the first fix: it makes the first clone
  EXPECT_GT(rel.counts.applied, 25);
}

TEST(EurocExcerpt, RtsSmootherBeatsTheForwardFilterAndAgreesAtTheEnd) {
  FusionOptions o = test::euroc_fix_options();
  o.smooth = true;
  const FusionOutput out = run(o, true);
  ASSERT_EQ(out.smoothed_body.size(), out.body.size());
  ASSERT_EQ(out.smoothed_epoch_states.size(), out.epoch_states.size());
  const double fwd = rms_error(out.body, 5.0), smo = rms_error(out.smoothed_body, 5.0);
  std::printf("excerpt: forward rms %.4f m, RTS smoothed %.4f m (after 5 s)\n", fwd, smo);
  EXPECT_LT(smo, 0.75 * fwd);
  // No future information after the last epoch: the smoothed state is the forward one there.
  const Vec15 d = out.epoch_states.back().boxminus(out.smoothed_epoch_states.back());
  EXPECT_LT(d.norm(), 1e-12);
  // The same run without smoothing gives the same forward trajectory (the log does not change the filter).
  const FusionOutput plain = run(test::euroc_fix_options(), true);
  EXPECT_EQ(plain.body.back().p, out.body.back().p);
  // Relative coupling cannot be smoothed (clones): a clear error, not a wrong answer.
  o.coupling.mode = CouplingOptions::Mode::Relative;
  EXPECT_THROW(run(o, true), std::invalid_argument);
}

}  // namespace
}  // namespace vinav

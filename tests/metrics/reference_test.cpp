// Reproduces every figure of ../shared/data/trajectory_reference/README.md (copied to tests/data): the official
// evaluate_ate.py / evaluate_rpe.py output on real TUM trajectories, to 1e-6 m, 1e-4 deg and exact pair counts.
#include <gtest/gtest.h>

#include "test_utils.h"
#include "vinav/eval/metrics/metrics.h"

namespace vinav {
namespace {

TumTrajectory read_ref(const std::string& name) {
  TumReadOptions o;
  o.tum_tool_semantics = true;  // as the scripts read: dict keyed by float(stamp), later line wins
  return read_tum_trajectory(test::data_path("trajectory_reference/" + name), o);
}

/// The script prints %f: agree to the printed 6 decimals (half a unit of the last digit, plus rounding slack).
void expect_stats(const ErrorStats& s, int pairs, const std::vector<double>& expected, double tol,
                  const std::string& what) {
  EXPECT_EQ(s.count, pairs) << what;
  const std::vector<double> got = {s.rmse, s.mean, s.median, s.std, s.min, s.max};
  const char* names[] = {"rmse", "mean", "median", "std", "min", "max"};
  for (int k = 0; k < 6; ++k)
    if (!std::isnan(expected[k])) {
      EXPECT_NEAR(got[k], expected[k], tol) << what << " " << names[k];
    }
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kM = 1e-6;     // metres, as printed (%f)
constexpr double kDeg = 1e-4;   // degrees (the brief's tolerance; the printed 6 decimals are also met, see below)

TEST(MetricsReference, ReadsTheFilesAsTheScripts) {
  EXPECT_EQ(read_ref("freiburg1_xyz-groundtruth.txt").poses.size(), 3000u);
  EXPECT_EQ(read_ref("freiburg1_xyz-rgbdslam.txt").poses.size(), 788u);
  EXPECT_EQ(read_ref("fr2_desk_groundtruth.txt").poses.size(), 20956u);  // one stamp twice: later line wins
  EXPECT_EQ(read_ref("fr2_desk_ORB.txt").poses.size(), 2893u);
  // Strictly, the repeated stamp is an error naming its line.
  try {
    read_tum_trajectory(test::data_path("trajectory_reference/fr2_desk_groundtruth.txt"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 10863);
  }
}

TEST(MetricsReference, AteRgbdslamFr1Xyz) {
  const AteResult r = compute_ate(read_ref("freiburg1_xyz-groundtruth.txt"), read_ref("freiburg1_xyz-rgbdslam.txt"));
  expect_stats(r.trans, 786, {0.013473, 0.012029, 0.011176, 0.006068, 0.000939, 0.034727}, 0.5e-6 + 1e-9, "fr1 ATE");
  EXPECT_EQ(r.pairs(), 786);
  EXPECT_NEAR(r.alignment.R.determinant(), 1.0, 1e-12);
}

TEST(MetricsReference, AteOrbFr2Desk) {
  const AteResult r = compute_ate(read_ref("fr2_desk_groundtruth.txt"), read_ref("fr2_desk_ORB.txt"));
  expect_stats(r.trans, 2223, {0.008144, 0.007514, 0.007432, 0.003140, 0.000332, 0.024329}, 0.5e-6 + 1e-9,
               "fr2 ATE");
}

TEST(MetricsReference, AteGreedyAssociationIsNotNearestNeighbour) {
  // The README: nearest-groundtruth-within-0.02 s per estimate would give 2225 pairs on fr2_desk; greedy gives 2223.
  const TumTrajectory gt = read_ref("fr2_desk_groundtruth.txt");
  const TumTrajectory est = read_ref("fr2_desk_ORB.txt");
  int nearest = 0;
  for (double t : est.stamps_s) {
    const int k = find_closest_index(gt.stamps_s, t);
    if (std::abs(gt.stamps_s[k] - t) < 0.02) ++nearest;
  }
  EXPECT_EQ(nearest, 2225);
  EXPECT_EQ(compute_ate(gt, est).pairs(), 2223);
}

/// RPE of rgbdslam on fr1/xyz at delta 1 of unit against evaluate_rpe.py: candidate and kept pairs, translation
/// (m) and rotation (deg) statistics, and the median the script prints unconverted (radians).
RpeResult expect_rpe_fr1_xyz(DeltaUnit unit, int candidates, int pairs, const std::vector<double>& trans,
                             const std::vector<double>& rot_deg, double printed_median, const std::string& what) {
  const RpeResult r =
      compute_rpe(read_ref("freiburg1_xyz-groundtruth.txt"), read_ref("freiburg1_xyz-rgbdslam.txt"), 1.0, unit);
  EXPECT_EQ(r.candidate_pairs, candidates) << what;
  expect_stats(r.trans, pairs, trans, kM, what + " trans");
  expect_stats(r.rot_deg, pairs, rot_deg, kDeg, what + " rot");
  EXPECT_NEAR(r.rot_median_as_printed_by_script, printed_median, kM) << what;
  return r;
}

TEST(MetricsReference, RpeRgbdslamFr1XyzOneFrame) {
  const RpeResult r =
      expect_rpe_fr1_xyz(DeltaUnit::Frames, 786, 783, {0.005763, 0.004816, 0.004123, 0.003165, 0.000171, 0.021212},
                         {0.352969, 0.300080, 0.262955, 0.185846, 0.016937, 1.633296}, 0.004589, "RPE 1 f");
  EXPECT_NEAR(r.gt_max_difference_s, 0.019999981, 1e-9);
  // The dropped pairs are the three the README names.
  for (const auto& [i, j] : r.pairs_est) EXPECT_FALSE(i >= 192 && i <= 194) << i;
}

TEST(MetricsReference, RpeRgbdslamFr1XyzOneSecond) {
  const RpeResult r =
      expect_rpe_fr1_xyz(DeltaUnit::Seconds, 757, 753, {0.021217, 0.019524, 0.019309, 0.008307, 0.000125, 0.048152},
                         {0.934480, 0.841472, 0.801085, 0.406421, 0.051003, 2.295985}, 0.013982, "RPE 1 s");
  for (const auto& p : std::vector<std::pair<int, int>>{{164, 193}, {165, 194}, {193, 223}, {194, 224}})
    EXPECT_EQ(std::count(r.pairs_est.begin(), r.pairs_est.end(), p), 0) << p.first;
}

TEST(MetricsReference, InMemoryOverloadAgreesWithFiles) {
  const TumTrajectory gt = read_ref("freiburg1_xyz-groundtruth.txt");
  const TumTrajectory est = read_ref("freiburg1_xyz-rgbdslam.txt");
  const AteResult a = compute_ate(gt.poses, est.poses);
  const AteResult b = compute_ate(gt, est);
  EXPECT_EQ(a.pairs(), b.pairs());
  EXPECT_NEAR(a.trans.rmse, b.trans.rmse, 1e-12);
  const RpeResult c = compute_rpe(gt.poses, est.poses, 1.0, DeltaUnit::Seconds);
  EXPECT_EQ(c.pairs(), 753);
  EXPECT_NEAR(c.trans.rmse, 0.021217, kM);
}

}  // namespace
}  // namespace vinav

// The filter against the batch on the real EuRoC V1_01 log (../shared/data/euroc_v1_01_easy) with the ready 1 Hz fix
// files, as `vinav run --smooth --smoother both [--config config/pipelines/euroc_v1_01.yaml]` and `vinav compare
// --gt state_20hz.csv --align none` do: the filter's NEES against the batch (covariance P_f − P_batch) per block,
// with the EuRoC noise scales (gyro ×3, accel ×10) and with the datasheet densities (the CLI's default), and the pose
// NEES of the filter and the batch against state_20hz itself (no alignment: the fixes are drawn in its world). Prints
// every figure; asserts the claims the README makes of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "test_utils.h"
#include "vinav/eval/config/run_config.h"
#include "vinav/eval/report/compare.h"
#include "vinav/eval/run/fusion_run.h"

namespace vinav {
namespace {

struct SeedNees {
  double pose = 0, pose_inside = 0, position = 0, attitude = 0, full = 0, diff_m = 0, batch_ate = 0;
  // Against state_20hz (no alignment: the fixes are in its world): pose, position, attitude; filter and batch.
  double truth_filter[3] = {NAN, NAN, NAN}, truth_batch[3] = {NAN, NAN, NAN};
  std::string truth_alignment;
  // The informed-subspace NEES per direction (pose, 15-D) and its epochs.
  double sub_pose = NAN, sub_full = NAN;
  int sub_full_epochs = 0, full_epochs = 0;
};

SeedNees run_seed(int seed, bool euroc_noise) {
  const auto euroc = test::shared_data_path("euroc_v1_01_easy");
  RunConfigFiles files;
  if (euroc_noise)
    files.pipeline = std::filesystem::path(VINAV_TEST_DATA_DIR).parent_path().parent_path() /
                     "config/pipelines/euroc_v1_01.yaml";
  RunConfig cfg = load_run_config(files, [&](RunConfig& c) {
    c.imu = euroc / "imu0.csv";
    c.poses = euroc / "fixes" / ("fixes_1hz_seed" + std::to_string(seed) + ".tum");
    c.pipeline.fusion.smooth = true;
    c.graph.smoother = "both";
  });
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vinav_compare_nees_" + std::to_string(seed) + (euroc_noise ? "_euroc" : "_datasheet"));
  std::filesystem::remove_all(dir);
  run_fusion(cfg, dir);
  CompareOptions o;
  o.runs = {dir};
  o.gt = euroc / "state_20hz.csv";
  o.align = AlignMode::None;
  o.nees_gauge = TruthGauge::None;  // the fixes are drawn in state_20hz's world (run_fusion writes no summary.json)
  const RunComparison r = compare_runs(o).front();
  SeedNees s;
  EXPECT_TRUE(r.nees.available) << r.nees.note;
  if (!r.nees.available) return s;
  s.pose = r.nees.blocks[0].mean;
  s.pose_inside = r.nees.blocks[0].inside;
  s.position = r.nees.blocks[1].mean;
  s.attitude = r.nees.blocks[2].mean;
  s.full = r.nees.blocks[3].used > 0 ? r.nees.blocks[3].mean : NAN;
  for (const FilterDifference& d : r.differences)
    if (d.smoother == "batch.tum") s.diff_m = d.pos_rmse;
  for (const TrajectoryComparison& c : r.rows)
    if (c.file == "batch.tum") s.batch_ate = c.ate_rmse;
  s.sub_pose = r.nees.subspace[0].per_dof;
  s.sub_full = r.nees.subspace[3].per_dof;
  s.sub_full_epochs = r.nees.subspace[3].epochs;
  s.full_epochs = r.nees.blocks[3].used;
  std::printf("seed %d, %-10s: informed-subspace NEES per direction: pose %.2f (%d epochs, %.2f directions), 15-D "
              "%.2f (%d epochs, %.2f directions)\n",
              seed, euroc_noise ? "EuRoC x3/x10" : "datasheet", s.sub_pose, r.nees.subspace[0].epochs,
              static_cast<double>(r.nees.subspace[0].dof_kept) / std::max(1, r.nees.subspace[0].epochs), s.sub_full,
              s.sub_full_epochs, static_cast<double>(r.nees.subspace[3].dof_kept) / std::max(1, s.sub_full_epochs));
  EXPECT_TRUE(r.truth_nees.available) << r.truth_nees.note;
  s.truth_alignment = r.truth_nees.gauge_text;
  for (const EstimatorTruthNees& e : r.truth_nees.estimators)
    for (int b = 0; b < 3; ++b) {
      if (e.table == "filter_covariance.csv") s.truth_filter[b] = e.blocks[b].mean;
      if (e.table == "batch_covariance.csv") s.truth_batch[b] = e.blocks[b].mean;
    }
  std::printf("seed %d, %-10s: against state_20hz (%s): filter pose %.2f, position %.2f, attitude %.2f; batch pose "
              "%.2f, position %.2f, attitude %.2f\n",
              seed, euroc_noise ? "EuRoC x3/x10" : "datasheet", s.truth_alignment.c_str(), s.truth_filter[0],
              s.truth_filter[1], s.truth_filter[2], s.truth_batch[0], s.truth_batch[1], s.truth_batch[2]);
  std::printf("seed %d, %-10s: pose NEES %.2f (%.0f %% of %d epochs inside), position %.2f, attitude %.2f, 15-D %.2f "
              "(%d epochs); fused - batch position RMSE %.2f cm; batch ATE %.2f cm\n",
              seed, euroc_noise ? "EuRoC x3/x10" : "datasheet", s.pose, 100 * s.pose_inside, r.nees.used,
              s.position, s.attitude, s.full, r.nees.blocks[3].used, 100 * s.diff_m, 100 * s.batch_ate);
  std::filesystem::remove_all(dir);
  return s;
}

TEST(CompareNees, EurocFilterAgainstTheBatch) {
  std::printf("\n== EuRoC V1_01, 1 Hz fixes: the filter's NEES against the batch, covariance P_f - P_batch ==\n");
  SeedNees e[3], d[3];
  for (int s = 0; s < 3; ++s) e[s] = run_seed(s + 1, true), d[s] = run_seed(s + 1, false);
  std::printf("CLAIM with the EuRoC noise scales the filter's pose is near-consistent with the batch (pose NEES %.2f / "
              "%.2f / %.2f against 6, position %.2f / %.2f / %.2f against 3), its attitude and 15-D state over-confident "
              "(attitude %.2f / %.2f / %.2f, 15-D %.1f / %.1f / %.1f against 15); with the datasheet densities the pose "
              "is over-confident (%.2f / %.2f / %.2f)\n",
              e[0].pose, e[1].pose, e[2].pose, e[0].position, e[1].position, e[2].position, e[0].attitude,
              e[1].attitude, e[2].attitude, e[0].full, e[1].full, e[2].full, d[0].pose, d[1].pose, d[2].pose);
  std::printf("CLAIM against state_20hz (no alignment), EuRoC noise scales: the filter's position is consistent "
              "(position NEES %.2f / %.2f / %.2f against 3, batch %.2f / %.2f / %.2f), its attitude over-confident "
              "(%.2f / %.2f / %.2f) and the batch's more so (%.2f / %.2f / %.2f): pose NEES filter %.2f / %.2f / %.2f, "
              "batch %.2f / %.2f / %.2f against 6\n",
              e[0].truth_filter[1], e[1].truth_filter[1], e[2].truth_filter[1], e[0].truth_batch[1],
              e[1].truth_batch[1], e[2].truth_batch[1], e[0].truth_filter[2], e[1].truth_filter[2],
              e[2].truth_filter[2], e[0].truth_batch[2], e[1].truth_batch[2], e[2].truth_batch[2],
              e[0].truth_filter[0], e[1].truth_filter[0], e[2].truth_filter[0], e[0].truth_batch[0],
              e[1].truth_batch[0], e[2].truth_batch[0]);
  std::printf("CLAIM the informed-subspace NEES keeps the 15-D check on %d / %d / %d epochs (the full-rank one on %d / %d "
              "/ %d), %.2f / %.2f / %.2f per direction (pose %.2f / %.2f / %.2f; 1 is consistent)\n",
              e[0].sub_full_epochs, e[1].sub_full_epochs, e[2].sub_full_epochs, e[0].full_epochs, e[1].full_epochs,
              e[2].full_epochs, e[0].sub_full, e[1].sub_full, e[2].sub_full, e[0].sub_pose, e[1].sub_pose,
              e[2].sub_pose);
  for (int s = 0; s < 3; ++s) {
    // Measured 142 epochs (126), 1.34 / 1.40 / 1.37 per direction; pose 1.15 / 1.34 / 1.26 (= the 6-D mean / 6).
    EXPECT_GT(e[s].sub_full_epochs, e[s].full_epochs);
    EXPECT_NEAR(e[s].sub_full, 1.37, 0.15);
    EXPECT_NEAR(e[s].sub_pose * 6, e[s].pose, 0.05 * e[s].pose);
  }
  for (int s = 0; s < 3; ++s) {
    // Measured (vinav compare --gt state_20hz.csv): position 2.58 / 2.93 / 2.90 (filter), 2.53 / 2.95 / 2.98 (batch);
    // attitude 13.26 / 13.97 / 11.41 (filter), 30.87 / 30.80 / 29.52 (batch); pose 16.12 / 17.02 / 14.48 and 33.36 /
    // 33.84 / 32.59.
    EXPECT_GT(e[s].truth_filter[1], 2.0);
    EXPECT_LT(e[s].truth_filter[1], 3.5);
    EXPECT_LT(e[s].truth_batch[1], 3.5);
    EXPECT_GT(e[s].truth_filter[2], 9.0);
    EXPECT_GT(e[s].truth_batch[2], 2 * e[s].truth_filter[2]);
    EXPECT_GT(e[s].truth_filter[0], 12.0);
    EXPECT_LT(e[s].truth_filter[0], 20.0);
    EXPECT_NE(e[s].truth_alignment.find("no alignment"), std::string::npos) << e[s].truth_alignment;
    // Measured 6.89 / 8.01 / 7.52 (87-93 % inside); position 2.55-2.87; attitude 4.38-5.17; 15-D 20.2-21.7 (37.2-37.8
    // with the batch's first-order bias correction only, repreintegration_passes = 0).
    EXPECT_GT(e[s].pose, 6.0);
    EXPECT_LT(e[s].pose, 8.5);
    EXPECT_GT(e[s].pose_inside, 0.85);
    EXPECT_LT(e[s].position, 3.5);
    EXPECT_GT(e[s].attitude, 3.9);
    EXPECT_GT(e[s].full, 17.5);
    // Measured 22.2 / 23.3 / 23.6: over-confident, as the NIS of 12.6.
    EXPECT_GT(d[s].pose, 15.0);
    EXPECT_GT(d[s].pose, 2 * e[s].pose);
  }
}

}  // namespace
}  // namespace vinav

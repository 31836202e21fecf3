// The filter against the batch on the real EuRoC V1_01 log (../shared/data/euroc_v1_01_easy) with the ready 1 Hz fix
// files, as `vinav run --smooth --smoother both [--config config/pipelines/euroc_v1_01.yaml]` and `vinav compare
// --gt state_20hz.csv --align none` do: the filter's NEES against the batch (covariance P_f − P_batch) per block,
// with the EuRoC noise scales (gyro ×3, accel ×10) and with the datasheet densities (the CLI's default). Prints every
// figure; asserts the claims the README makes of them.
#include <gtest/gtest.h>

#include <cstdio>

#include "test_utils.h"
#include "vinav/eval/config/run_config.h"
#include "vinav/eval/report/compare.h"
#include "vinav/eval/run/fusion_run.h"

namespace vinav {
namespace {

struct SeedNees {
  double pose = 0, pose_inside = 0, position = 0, attitude = 0, full = 0, diff_m = 0, batch_ate = 0;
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
  for (int s = 0; s < 3; ++s) {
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

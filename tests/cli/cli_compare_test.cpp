// `vinav run --smoother` and `vinav compare` end to end on the 31 s EuRoC excerpt (tests/data/euroc_30s).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "test_utils.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav {
namespace {

using test::slurp;

std::filesystem::path temp(const std::string& name) { return test::temp_path("compare", name); }
using test::vinav;

std::string fixes_run(const std::filesystem::path& out, const std::string& extra) {
  return "run --imu " + test::data_path("euroc_30s/imu0.csv").string() + " --poses " +
         test::data_path("euroc_30s/fixes_1hz_seed1.tum").string() + " --quiet --smooth " + extra + " --out " +
         out.string();
}

TEST(CliCompare, SmootherWritesWindowAndBatchAndCompareTablesThem) {
  const auto run = temp("run");
  const test::CliRun r = vinav(fixes_run(run, "--smoother both --window-size 5"));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"batch.tum", "window.tum", "window_lag.tum", "smoothed.tum", "fused.tum",
                        "filter_covariance.csv", "batch_covariance.csv"})
    EXPECT_TRUE(std::filesystem::exists(run / f)) << f;
  const auto summary = nlohmann::json::parse(slurp(run / "summary.json"));
  ASSERT_TRUE(summary["fusion"].contains("graph"));
  EXPECT_EQ(summary["fusion"]["graph"]["window"]["size"], 5);
  EXPECT_NE(summary["fusion"]["graph"]["batch"]["linear_solver"].get<std::string>().find("SPARSE_NORMAL_CHOLESKY"),
            std::string::npos);
  // The batch covers the same span as the filter's trajectory.
  const auto batch = read_tum_trajectory(run / "batch.tum").poses, fused = read_tum_trajectory(run / "fused.tum").poses;
  EXPECT_EQ(batch.back().t, fused.back().t);

  const auto md = temp("compare.md");
  const test::CliRun c = vinav("compare " + run.string() + " --gt " +
                               test::data_path("euroc_30s/state_20hz.csv").string() + " --align none --out " +
                               md.string());
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(slurp(md), c.out);
  for (const char* f : {"| batch.tum |", "| window_lag.tum |", "| smoothed.tum |", "alignment none",
                        "### the filter against the smoothers", "filter NEES against the batch at the",
                        "| pose [dp, dtheta] | 6 |", "### NEES against the reference",
                        "alignment: no alignment (the reference is taken as in the estimators' world) (auto: pose fixes",
                        "| filter (posterior after each epoch) | filter_covariance.csv |",
                        "| batch (keyframes) | batch_covariance.csv |"})
    EXPECT_NE(c.out.find(f), std::string::npos) << f << "\n" << c.out;
  // The plots beside compare.md, named after it.
  auto png = [&](const char* what) { return md.parent_path() / (md.stem().string() + "_1_" + what + ".png"); };
  for (const char* what : {"trajectories", "error", "filter_vs_batch", "nees_truth"}) {
    EXPECT_TRUE(std::filesystem::exists(png(what))) << png(what);
    EXPECT_NE(c.out.find(png(what).filename().string()), std::string::npos) << what;
    std::filesystem::remove(png(what));
  }
  // Without groundtruth, the folder is compared against its own batch solution.
  const test::CliRun self = vinav("compare " + run.string() + " --no-plots --out " + md.string());
  ASSERT_EQ(self.status, 0) << self.err;
  EXPECT_NE(self.out.find("no groundtruth"), std::string::npos) << self.out;
  EXPECT_EQ(self.out.find("| batch.tum | body"), std::string::npos);  // no ATE row of the reference itself
  // Two folders make a study table.
  const test::CliRun two =
      vinav("compare " + run.string() + " " + run.string() + " --no-plots --out " + md.string());
  ASSERT_EQ(two.status, 0) << two.err;
  EXPECT_NE(two.out.find("## study"), std::string::npos);
  EXPECT_NE(two.out.find("filter pose NEES vs batch"), std::string::npos) << two.out;
  EXPECT_FALSE(std::filesystem::exists(png("trajectories")));
  std::filesystem::remove_all(run);
  std::filesystem::remove(md);
}

TEST(CliCompare, AFusedRunWithoutSmootherHasTheFiltersNeesAgainstTheTruth) {
  const auto run = temp("filter_only");
  const test::CliRun r = vinav(fixes_run(run, ""));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(run / "filter_covariance.csv"));  // every fused run writes it
  const auto md = temp("filter_only.md");
  const std::string gt = test::data_path("euroc_30s/state_20hz.csv").string();
  const test::CliRun c = vinav("compare " + run.string() + " --gt " + gt + " --no-plots --nees-gauge start --out " +
                               md.string());
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("4-DOF start gauge"), std::string::npos) << c.out;  // as asked, not auto
  EXPECT_NE(c.out.find("| filter (posterior after each epoch) | filter_covariance.csv |"), std::string::npos);
  const test::CliRun bad = vinav("compare " + run.string() + " --gt " + gt + " --nees-gauge se3 --out " + md.string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("--nees-gauge must be auto, start or none, got 'se3'"), std::string::npos) << bad.err;
  std::filesystem::remove_all(run);
  std::filesystem::remove(md);
}

TEST(CliCompare, EstimateTdPutsTheOffsetAndItsSigmaInTheSummary) {
  const auto run = temp("td");
  const test::CliRun r = vinav(fixes_run(run, "--smoother batch --estimate-td --td-sigma 0.01"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto graph = nlohmann::json::parse(slurp(run / "summary.json"))["fusion"]["graph"];
  EXPECT_EQ(graph["time_offset"]["td0_s"], 0.0);
  EXPECT_EQ(graph["time_offset"]["prior_sigma_s"], 0.01);
  ASSERT_TRUE(graph["batch"]["td_s"].is_number()) << graph.dump();
  ASSERT_TRUE(graph["batch"]["td_sigma_s"].is_number()) << graph.dump();
  // 1 Hz fixes say little about td: σ is below the prior's and the estimate within the bound.
  EXPECT_GT(graph["batch"]["td_sigma_s"].get<double>(), 0.0);
  EXPECT_LT(graph["batch"]["td_sigma_s"].get<double>(), 0.01);
  EXPECT_LT(std::abs(graph["batch"]["td_s"].get<double>()), 0.1);
  const test::CliRun alone = vinav(fixes_run(temp("td_alone"), "--estimate-td"));
  EXPECT_NE(alone.status, 0);
  EXPECT_NE(alone.err.find("--estimate-td"), std::string::npos) << alone.err;
  std::filesystem::remove_all(run);
  std::filesystem::remove_all(temp("td_alone"));
}

TEST(CliCompare, TheGraphsRobustLossIsTheFiltersUnlessGiven) {
  auto huber = [&](const std::string& name, const std::string& flags) {
    const auto run = temp(name);
    const test::CliRun r = vinav(fixes_run(run, "--smoother batch " + flags));
    EXPECT_EQ(r.status, 0) << r.err;
    const double p = nlohmann::json::parse(slurp(run / "summary.json"))["fusion"]["graph"]["huber_probability"];
    std::filesystem::remove_all(run);
    return p;
  };
  EXPECT_EQ(huber("huber_default", ""), 0.99);  // filter.robust.huber_probability
  EXPECT_EQ(huber("huber_off", "--no-robust"), 0.0);
  EXPECT_EQ(huber("huber_given", "--no-robust --graph-huber 0.95"), 0.95);
}

TEST(CliCompare, BadInputIsNamed) {
  const auto empty = temp("empty");
  std::filesystem::create_directories(empty);
  const test::CliRun r = vinav("compare " + empty.string() + " --out " + temp("x.md").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("no trajectory"), std::string::npos) << r.err;
  const test::CliRun bad = vinav(fixes_run(temp("bad"), "--smoother sometimes"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("--smoother"), std::string::npos) << bad.err;
  std::filesystem::remove_all(empty);
  std::filesystem::remove_all(temp("bad"));
}

}  // namespace
}  // namespace vinav

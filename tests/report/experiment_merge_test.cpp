// The experiment as independent jobs: two shards merged give the unsharded study's tables; a failed job is reported,
// not fatal; a slice alone lists the other's jobs as missing; bad folders are named. The jobs here are synthetic
// (a trajectory offset from the paper's path per seed and estimator, judged by the real control-point evaluator), so
// that the test exercises plan, shards, workers, result files, merge and report in milliseconds.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <stdexcept>

#include "temp_files.h"
#include "test_utils.h"
#include "vinav/eval/report/control_points.h"
#include "vinav/eval/report/experiment_jobs.h"
#include "vinav/eval/report/experiment_paper.h"
#include "vinav/eval/report/experiment_report.h"
#include "vinav/eval/report/experiment_runs.h"
#include "vinav/sensors/errors.h"

namespace vinav {
namespace {

constexpr Timestamp kTenthSecond = 100'000'000;

std::vector<StampedPose> path_through(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& offset) {
  std::vector<StampedPose> out;
  Timestamp t = 0;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const int steps = std::max(1, static_cast<int>((pts[i + 1] - pts[i]).norm() / 0.025));  // 0.25 m/s at 10 Hz
    for (int k = 0; k < steps; ++k, t += kTenthSecond) {
      StampedPose p;
      p.t = t;
      p.p.head<2>() = pts[i] + (pts[i + 1] - pts[i]) * (static_cast<double>(k) / steps) + offset;
      out.push_back(p);
    }
  }
  StampedPose last;
  last.t = t;
  last.p.head<2>() = pts.back() + offset;
  out.push_back(last);
  return out;
}

// A sim job's result in the real jobs' form; the line path's seed 2 fails.
nlohmann::json synthetic_job(const ExperimentJob& job, const JobContext&) {
  if (job.kind != "sim") throw std::logic_error("only sim jobs in this test");
  if (job.scenario == "line" && job.seed == 2) throw std::runtime_error("synthetic failure of " + job.id);
  const auto waypoints = paper_control_waypoints(job.scenario);
  const auto truth = path_through(waypoints, Eigen::Vector2d::Zero());
  const auto passes = find_control_point_passes(truth, waypoints);
  nlohmann::json r = {{"kind", "sim"},  {"scenario", job.scenario}, {"seed", job.seed},
                      {"truth", planar_series(truth, 10, 0)},
                      {"world", {{"frames", truth.size() / 10}, {"duration_s", truth.back().t * 1e-9},
                                 {"path_length_m", 1.0}, {"speed_min_mps", 0.25}, {"speed_max_mps", 0.25}}}};
  nlohmann::json est = nlohmann::json::object();
  int e = 0;
  for (const EstimatorSpec& spec : experiment_estimators()) {
    const Eigen::Vector2d off(0.01 * job.seed + 0.02 * e, -0.005 * job.seed * (e + 1));
    const auto estimate = path_through(waypoints, off);
    const ControlPointTable t = evaluate_control_points(passes, estimate);
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& row : t.rows)
      rows.push_back({{"waypoint", row.pass.waypoint}, {"true", {row.pass.truth.x(), row.pass.truth.y()}},
                      {"has_estimate", row.has_estimate}, {"estimate", {row.estimate.x(), row.estimate.y()}},
                      {"miss_m", row.pass.miss_m}});
    est[spec.name] = {{"ok", true}, {"label", spec.label}, {"control", rows},
                      {"mean_abs", {t.mean_abs_error.x(), t.mean_abs_error.y()}}, {"mean_dist_m", t.mean_distance_m},
                      {"ate_m", off.norm()}, {"rpe_m", 0.001 * (e + 1)}, {"nis_mean", 6.0}, {"lambda_mean", 1.0},
                      {"series", planar_series(estimate, 10, 0)}};
    est[spec.name]["series"]["err"] = std::vector<double>(est[spec.name]["series"]["t"].size(), off.norm());
    ++e;
  }
  r["frontends"]["default"] = {{"vo", {{"frames", 10}, {"failed", job.seed - 1}}}, {"estimators", est}};
  return r;
}

ExperimentSettings small_settings() {
  ExperimentSettings s;
  s.seeds = 3;
  s.frontends = {"default"};
  s.fr1_frames = 0;
  s.feature_pairs = 0;
  s.slam_runs = 0;
  return s;
}

RunJobsOptions run_options(const std::filesystem::path& dir, int workers, const std::string& shard) {
  RunJobsOptions o;
  o.out_dir = dir;
  o.settings = small_settings();
  o.workers = workers;
  o.shard = shard;
  o.progress = false;
  return o;
}

TEST(ExperimentJobs, SettingsRulesNameTheFieldOrFlag) {
  ExperimentSettings s;
  EXPECT_EQ(test::why_invalid(s), "");
  s.seeds = 0;
  EXPECT_EQ(test::why_invalid(s), "--seeds: expected an integer >= 1, got 0");
  s = ExperimentSettings{};
  s.scenarios = {"line", "spiral"};
  EXPECT_EQ(test::why_invalid(s), "scenarios: unknown scenario 'spiral' (line, ellipse or polygon)");
  s = ExperimentSettings{};
  s.fr1_imu_seeds = 0;  // the one count that must be >= 1 (was worded "counts must be >= 0" with the others)
  EXPECT_EQ(test::why_invalid(s), "fr1_imu_seeds: expected an integer >= 1, got 0");
  s = ExperimentSettings{};
  s.slam_runs = 0;
  EXPECT_EQ(test::why_invalid(s), "");
}

TEST(ExperimentJobs, PlanAndShardsCoverEveryJobOnce) {
  ExperimentSettings s;
  const auto plan = plan_experiment(s);
  EXPECT_EQ(plan.size(), 3u * 5u + 1u + 2u + 1u);  // sim × seeds, features, two SLAM filters, fr1 fusion
  std::set<std::string> ids;
  for (int k = 1; k <= 4; ++k)
    for (const auto& j : shard_jobs(plan, k, 4)) EXPECT_TRUE(ids.insert(j.id).second) << j.id;
  EXPECT_EQ(ids.size(), plan.size());
  int k = 0, n = 0;
  parse_shard("2/3", &k, &n);
  EXPECT_EQ(k, 2);
  EXPECT_EQ(n, 3);
  for (const char* bad : {"3/2", "0/1", "1", "a/b", "1/2x", "1/0"}) EXPECT_THROW(parse_shard(bad, &k, &n), std::invalid_argument) << bad;
  ExperimentSettings quick = ExperimentSettings::quick_settings();
  EXPECT_TRUE(quick.quick);
  EXPECT_EQ(plan_experiment(quick).size(), 3u + 1u + 2u + 1u);
}

TEST(ExperimentJobs, TwoShardsMergedGiveTheUnshardedTables) {
  const test::TempDir tmp;
  const auto tables = test::data_path("paper_tables");
  const auto plan = plan_experiment(small_settings());
  const auto whole = run_experiment_jobs(plan, synthetic_job, run_options(tmp.path() / "whole", 2, "1/1"));
  ASSERT_EQ(whole.size(), 9u);
  int failed = 0;
  for (const auto& o : whole) failed += o.ok ? 0 : 1;
  EXPECT_EQ(failed, 1);  // not fatal to the others
  run_experiment_jobs(shard_jobs(plan, 1, 2), synthetic_job, run_options(tmp.path() / "a", 1, "1/2"));
  run_experiment_jobs(shard_jobs(plan, 2, 2), synthetic_job, run_options(tmp.path() / "b", 1, "2/2"));

  const MergedOutcomes m_whole = read_experiment_outcomes({tmp.path() / "whole"});
  const MergedOutcomes m_merged = read_experiment_outcomes({tmp.path() / "a", tmp.path() / "b"});
  EXPECT_TRUE(m_whole.missing.empty());
  EXPECT_TRUE(m_merged.missing.empty());
  const std::string t_whole = experiment_tables_markdown(m_whole, tables);
  const std::string t_merged = experiment_tables_markdown(m_merged, tables);
  EXPECT_EQ(t_whole, t_merged);
  EXPECT_NE(t_whole.find("failed: `sim-line-s2`: synthetic failure of sim-line-s2"), std::string::npos) << t_whole;
  EXPECT_NE(t_whole.find("Table 9 form"), std::string::npos);
  // The mean over the seeds that ran: polygon Kinect-only offsets 0.01 s per seed in x -> mean 0.02 over seeds 1-3.
  EXPECT_NE(t_whole.find("| 0.020 ± 0.010 |"), std::string::npos) << t_whole;

  // One slice alone: the other slice's jobs are missing, and say so.
  const MergedOutcomes m_a = read_experiment_outcomes({tmp.path() / "a"});
  EXPECT_EQ(m_a.missing.size() + m_a.outcomes.size(), plan.size());
  EXPECT_FALSE(m_a.missing.empty());
  EXPECT_NE(experiment_tables_markdown(m_a, tables).find("- missing: `"), std::string::npos);

  // The full report writes its files.
  ExperimentReportOptions ro;
  ro.out_dir = tmp.path() / "report";
  ro.tables_dir = tables;
  ro.command = "test";
  const auto report = write_experiment_report(m_merged, ro);
  EXPECT_TRUE(std::filesystem::exists(report));
  EXPECT_TRUE(std::filesystem::exists(ro.out_dir / "tables" / "control_points.csv"));
  EXPECT_TRUE(std::filesystem::exists(ro.out_dir / "figures" / "polygon_trajectory.png"));
  EXPECT_TRUE(std::filesystem::exists(ro.out_dir / "figures" / "polygon_error.png"));
}

TEST(ExperimentJobs, SlicesOfDifferentStudiesOrNoPlanAreRefused) {
  const test::TempDir tmp;
  const auto plan = plan_experiment(small_settings());
  run_experiment_jobs(shard_jobs(plan, 1, 2), synthetic_job, run_options(tmp.path() / "a", 1, "1/2"));
  RunJobsOptions other = run_options(tmp.path() / "b", 1, "2/2");
  other.settings.seeds = 2;
  run_experiment_jobs(shard_jobs(plan_experiment(other.settings), 2, 2), synthetic_job, other);
  EXPECT_THROW(read_experiment_outcomes({tmp.path() / "a", tmp.path() / "b"}), InputError);
  EXPECT_THROW(read_experiment_outcomes({tmp.path() / "none"}), InputError);
  tmp.write("bad/plan.json", "{ not json");
  EXPECT_THROW(read_experiment_outcomes({tmp.path() / "bad"}), InputError);
}

}  // namespace
}  // namespace vinav

// `vinav experiment paper` (the paper's experiments as independent jobs, then one report) and
// `vinav experiment merge DIR...` (one report from the slices of a sharded study).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli_command.h"
#include "commands.h"
#include "shared_data.h"
#include "vinav/eval/report/experiment_jobs.h"
#include "vinav/eval/report/experiment_paper.h"
#include "vinav/eval/report/experiment_report.h"

namespace vinav::cli {
namespace {

struct ExperimentCli {
  std::string out = "experiment";
  std::string data;
  bool quick = false;
  int seeds = 0;  // 0: 5, or 1 with --quick
  int jobs = 1;
  std::string shard = "1/1";
  bool keep_worlds = false;
  bool quiet = false;
  std::vector<std::string> merge_dirs;
  std::string command_line;
};

std::filesystem::path report_and_print(const MergedOutcomes& merged, const std::filesystem::path& out,
                                       const std::filesystem::path& data, const std::string& command) {
  ExperimentReportOptions ro;
  ro.out_dir = out;
  ro.tables_dir = data / "paper_tables";
  ro.command = command;
  const std::filesystem::path report = write_experiment_report(merged, ro);
  std::cout << experiment_console_summary(merged, ro.tables_dir);
  int failed = 0;
  for (const JobOutcome& o : merged.outcomes) failed += o.ok ? 0 : 1;
  std::cout << "\n" << merged.outcomes.size() << " jobs, " << failed << " failed, " << merged.missing.size()
            << " missing. Report: " << std::filesystem::absolute(report).lexically_normal().string() << "\n";
  return report;
}

void run_paper(const ExperimentCli& c) {
  ExperimentSettings s = c.quick ? ExperimentSettings::quick_settings() : ExperimentSettings{};
  if (c.seeds > 0) s.seeds = c.seeds;
  std::string why;
  if (!s.IsValid(&why)) throw std::invalid_argument(why);
  int k = 1, n = 1;
  parse_shard(c.shard, &k, &n);
  const std::filesystem::path data = find_data_dir(c.data, "");
  RunJobsOptions o;
  o.out_dir = c.out;
  o.data_dir = data;
  o.settings = s;
  o.shard = c.shard;
  o.workers = c.jobs;
  o.keep_worlds = c.keep_worlds;
  o.progress = !c.quiet;
  const std::vector<ExperimentJob> all = plan_experiment(s);
  const std::vector<ExperimentJob> mine = shard_jobs(all, k, n);
  if (!c.quiet)
    std::cerr << "vinav experiment paper: " << mine.size() << " of " << all.size() << " jobs (shard " << c.shard
              << "), " << c.jobs << " at once, data " << data.string() << " -> " << c.out << "\n";
  run_experiment_jobs(mine, run_paper_experiment_job, o);
  if (n > 1) {
    std::cout << "vinav experiment paper: slice " << c.shard << " written to " << c.out
              << "; build the report with: vinav experiment merge DIR_1 ... DIR_" << n << "\n";
    return;
  }
  report_and_print(read_experiment_outcomes({c.out}), c.out, data, c.command_line);
}

void run_merge(const ExperimentCli& c) {
  std::vector<std::filesystem::path> dirs(c.merge_dirs.begin(), c.merge_dirs.end());
  const MergedOutcomes merged = read_experiment_outcomes(dirs);
  const std::filesystem::path data = find_data_dir(c.data, "");
  report_and_print(merged, c.out.empty() ? dirs.front() : std::filesystem::path(c.out), data, c.command_line);
}

}  // namespace

void add_experiment_command(CLI::App& app, const std::string& command_line) {
  CLI::App* exp = app.add_subcommand("experiment", "The paper's experiments reproduced side by side, with a report");
  exp->require_subcommand(1);
  const auto [paper, p] = add_command<ExperimentCli>(
      *exp, "paper", run_paper,
      "Run the paper's experiments as independent jobs and write DIR/report.md with the paper's Tables 1-10 beside "
      "ours: Tables 1-2 (improved vs classic SIFT on real fr1_xyz pairs), 3-4 (2-D EKF/AFEKF-SLAM), 5-10 (line, "
      "ellipse, polygon in a simulated world at 1 Hz camera / 100 Hz IMU: Kinect-only VO vs IMU/Kinect EKF and "
      "AFEKF, control points, ATE/RPE, mean and spread over seeds), the paper's own front end on the same runs, the "
      "fusion on real fr1_xyz with a semi-real IMU, figures and a reading. CSV/JSON behind every table.");
  p->command_line = command_line;
  paper->add_option("--out", p->out, "output folder (created)")->capture_default_str();
  paper->add_flag("--quick", p->quick,
                  "the small study of `make demo`: 1 seed, 60 fr1_xyz frames, 3 feature pairs, 10 SLAM runs");
  paper->add_option("--seeds", p->seeds, "simulated worlds per path (default 5; 1 with --quick)")
      ->check(CLI::PositiveNumber);
  paper->add_option("--jobs", p->jobs, "jobs run at once on this machine (threads)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  paper->add_option("--shard", p->shard,
                    "run only the K-th of N slices of the jobs (for a Slurm job array or GNU parallel); merge the "
                    "slices with `vinav experiment merge`")
      ->capture_default_str();
  paper->add_option("--data", p->data, "the shared data folder (default: $VINAV_SHARED_DATA or ../shared/data)")
      ->check(CLI::ExistingDirectory);
  paper->add_flag("--keep-worlds", p->keep_worlds, "keep the rendered simulated worlds (large) in the job folders");
  paper->add_flag("--quiet", p->quiet, "no progress line on stderr");

  const auto [merge, mg] = add_command<ExperimentCli>(
      *exp, "merge", run_merge,
      "Build one report from the output folders of the slices of a study (`vinav experiment paper --shard K/N`). "
      "Jobs missing from every slice are listed in the report.");
  mg->command_line = command_line;
  mg->out.clear();
  merge->add_option("dirs", mg->merge_dirs, "the slices' output folders")->required()->check(CLI::ExistingDirectory);
  merge->add_option("--out", mg->out, "where the report goes (default: the first folder)");
  merge->add_option("--data", mg->data, "the shared data folder (for the paper's tables)")
      ->check(CLI::ExistingDirectory);
}

}  // namespace vinav::cli

// The paper experiment as independent jobs: the plan (which jobs a study has), slices of it for a cluster scheduler
// (--shard K/N), a bounded number of worker threads on one machine (--jobs J), one result file per job, and reading
// the results of several output folders back for one report (`vinav experiment merge`).
//
// Output folder layout: plan.json (settings, the shard, the planned job ids) and jobs/<id>/result.json
// ({"job", "status": "ok"|"failed", "error", "seconds", "result"}) plus whatever the job writes beside it.
// A job that throws is recorded as failed with its message; the others go on.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vinav {

/// What shapes the jobs of a study (stored in plan.json; slices merged together must agree on it).
struct ExperimentSettings {
  bool quick = false;                 ///< --quick: the small study `make demo` runs (fewer seeds, frames, runs)
  int seeds = 5;                      ///< simulated worlds per scenario (seed 1..seeds)
  std::vector<std::string> scenarios = {"line", "ellipse", "polygon"};
  std::vector<std::string> frontends = {"default", "paper"};  ///< VO presets run on every simulated world
  int fr1_frames = 300;               ///< real fr1_xyz frames for the fusion with the semi-real IMU
  int fr1_imu_seeds = 3;              ///< IMU noise draws of that fusion
  int feature_pairs = 16;             ///< real fr1_xyz pairs k -> k+5 for Tables 1-2
  int slam_runs = 50;                 ///< Monte-Carlo runs per filter for Tables 3-4
  double sim_duration_s = 0.0;        ///< 0: one full pass of each paper path; > 0: only that long (tests)
  /// The settings of --quick (seeds given explicitly still win, see the CLI).
  static ExperimentSettings quick_settings();
  nlohmann::json to_json() const;
  static ExperimentSettings from_json(const nlohmann::json& j);
  bool IsValid(std::string* error) const;
};

/// One independent job of the study.
struct ExperimentJob {
  std::string id;        ///< unique, file-name safe: "sim-polygon-s1", "features", "slam-ekf", "fr1-fusion"
  std::string kind;      ///< "sim" | "features" | "slam" | "fr1"
  std::string scenario;  ///< sim: line|ellipse|polygon; slam: ekf|afekf
  int seed = 0;          ///< sim: the world's seed
  int weight = 1;        ///< rough cost (frames to process), for the progress bar and the order of work
  nlohmann::json to_json() const;
  static ExperimentJob from_json(const nlohmann::json& j);
};

/// Every job of a study, in a fixed order (the same settings give the same list).
std::vector<ExperimentJob> plan_experiment(const ExperimentSettings& settings);

/// The k-th (1-based) of n slices: the jobs whose index in the plan is ≡ k−1 (mod n). Throws std::invalid_argument
/// unless 1 ≤ k ≤ n.
std::vector<ExperimentJob> shard_jobs(const std::vector<ExperimentJob>& jobs, int k, int n);
/// Parses "K/N"; throws std::invalid_argument naming the text otherwise.
void parse_shard(const std::string& text, int* k, int* n);

/// What a job gets besides its description.
struct JobContext {
  std::filesystem::path dir;          ///< jobs/<id>/ (created)
  std::filesystem::path data_dir;     ///< ../shared/data (tum_fr1_xyz, paper_tables, bailey_slam)
  ExperimentSettings settings;
  int threads = 1;                    ///< threads the job may use itself (1 when several jobs run at once)
  bool keep_worlds = false;           ///< keep rendered simulated worlds (large) in the job folder
  std::function<void(const std::string&)> status;  ///< a short note for the progress line (may be empty)
};

/// Runs one job and returns its result (thrown errors make the job "failed").
using JobRunner = std::function<nlohmann::json(const ExperimentJob&, const JobContext&)>;

/// The record of one job (jobs/<id>/result.json).
struct JobOutcome {
  ExperimentJob job;
  bool ok = false;
  std::string error;       ///< why it failed (ok = false)
  double seconds = 0.0;    ///< wall time of the job
  nlohmann::json result;   ///< what the runner returned (null when failed)
  std::filesystem::path dir;  ///< where it was found
};

struct RunJobsOptions {
  std::filesystem::path out_dir;
  std::filesystem::path data_dir;
  ExperimentSettings settings;
  std::string shard = "1/1";          ///< recorded in plan.json
  int workers = 1;                    ///< --jobs J: jobs at once (threads)
  bool keep_worlds = false;
  bool progress = true;               ///< the progress line on stderr
};

/// Writes plan.json, runs the jobs on `workers` threads (heaviest first) and writes each result.json as soon as the
/// job ends. Returns the outcomes in the order of `jobs`.
std::vector<JobOutcome> run_experiment_jobs(const std::vector<ExperimentJob>& jobs, const JobRunner& runner,
                                            const RunJobsOptions& options);

/// What the output folders of one study hold together.
struct MergedOutcomes {
  ExperimentSettings settings;
  std::vector<ExperimentJob> planned;      ///< the full plan of the settings
  std::vector<JobOutcome> outcomes;        ///< in plan order; only the jobs found
  std::vector<std::string> missing;        ///< planned jobs that no folder holds a result for
  std::vector<std::string> shards;         ///< the "K/N" of each folder
};

/// Reads plan.json and jobs/*/result.json of each folder. Throws InputError when a folder has no plan.json, a file is
/// malformed, or the folders' settings differ; a job found twice keeps the first folder's result.
MergedOutcomes read_experiment_outcomes(const std::vector<std::filesystem::path>& dirs);

}  // namespace vinav

// The paper experiment as independent jobs: plan, shards, worker threads, result files, merging folders.
#include "vinav/eval/report/experiment_jobs.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <iostream>
#include <mutex>
#include <numeric>
#include <set>
#include <stdexcept>
#include <thread>

#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

ExperimentSettings ExperimentSettings::quick_settings() {
  ExperimentSettings s;
  s.quick = true;
  s.seeds = 1;
  s.fr1_frames = 60;
  s.fr1_imu_seeds = 1;
  s.feature_pairs = 3;
  s.slam_runs = 10;
  return s;
}

nlohmann::json ExperimentSettings::to_json() const {
  return {{"quick", quick},           {"seeds", seeds},           {"scenarios", scenarios},
          {"frontends", frontends},   {"fr1_frames", fr1_frames}, {"fr1_imu_seeds", fr1_imu_seeds},
          {"feature_pairs", feature_pairs}, {"slam_runs", slam_runs}, {"sim_duration_s", sim_duration_s}};
}

ExperimentSettings ExperimentSettings::from_json(const nlohmann::json& j) {
  ExperimentSettings s;
  s.quick = j.at("quick").get<bool>();
  s.seeds = j.at("seeds").get<int>();
  s.scenarios = j.at("scenarios").get<std::vector<std::string>>();
  s.frontends = j.at("frontends").get<std::vector<std::string>>();
  s.fr1_frames = j.at("fr1_frames").get<int>();
  s.fr1_imu_seeds = j.at("fr1_imu_seeds").get<int>();
  s.feature_pairs = j.at("feature_pairs").get<int>();
  s.slam_runs = j.at("slam_runs").get<int>();
  s.sim_duration_s = j.value("sim_duration_s", 0.0);
  return s;
}

bool ExperimentSettings::IsValid(std::string* error) const {
  const auto unknown = std::find_if(scenarios.begin(), scenarios.end(), [](const std::string& s) {
    return s != "line" && s != "ellipse" && s != "polygon";
  });
  const std::string unknown_name = unknown == scenarios.end() ? "" : *unknown;
  // --seeds as the flag, the rest as their keys in settings.json.
  return FieldCheck(error)
      .integer("--seeds", seeds, 1)
      .rule("scenarios", unknown == scenarios.end(),
            "unknown scenario '" + unknown_name + "' (line, ellipse or polygon)")
      .rule("frontends", !frontends.empty(), "at least one front end")
      .integer("fr1_frames", fr1_frames, 0)
      .integer("feature_pairs", feature_pairs, 0)
      .integer("slam_runs", slam_runs, 0)
      .integer("fr1_imu_seeds", fr1_imu_seeds, 1)
      .number("sim_duration_s", sim_duration_s, Bounds::non_negative())
      .ok();
}

nlohmann::json ExperimentJob::to_json() const {
  return {{"id", id}, {"kind", kind}, {"scenario", scenario}, {"seed", seed}, {"weight", weight}};
}

ExperimentJob ExperimentJob::from_json(const nlohmann::json& j) {
  ExperimentJob job;
  job.id = j.at("id").get<std::string>();
  job.kind = j.at("kind").get<std::string>();
  job.scenario = j.at("scenario").get<std::string>();
  job.seed = j.at("seed").get<int>();
  job.weight = j.at("weight").get<int>();
  return job;
}

std::vector<ExperimentJob> plan_experiment(const ExperimentSettings& s) {
  std::vector<ExperimentJob> jobs;
  // Frames per pass of the paper paths at 1 Hz (0.25 m/s), for the weights only.
  auto frames = [](const std::string& scenario) { return scenario == "line" ? 5 : scenario == "ellipse" ? 75 : 48; };
  const int frontend_cost = static_cast<int>(s.frontends.size()) + 1;  // rendering ~ one VO pass
  for (const std::string& scenario : s.scenarios)
    for (int seed = 1; seed <= s.seeds; ++seed)
      jobs.push_back({fmt::format("sim-{}-s{}", scenario, seed), "sim", scenario, seed,
                      frames(scenario) * frontend_cost});
  if (s.feature_pairs > 0) jobs.push_back({"features", "features", "", 0, 3 * s.feature_pairs});
  if (s.slam_runs > 0)
    for (const char* f : {"ekf", "afekf"})
      jobs.push_back({std::string("slam-") + f, "slam", f, 0, std::max(1, s.slam_runs / 5)});
  if (s.fr1_frames > 0) jobs.push_back({"fr1-fusion", "fr1", "", 0, s.fr1_frames});
  return jobs;
}

void parse_shard(const std::string& text, int* k, int* n) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    size_t a = 0, b = 0;
    *k = std::stoi(text.substr(0, slash), &a);
    *n = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard must be K/N (e.g. 2/4), got '" + text + "'");
  }
  if (*n < 1 || *k < 1 || *k > *n)
    throw std::invalid_argument("--shard K/N needs 1 <= K <= N, got '" + text + "'");
}

std::vector<ExperimentJob> shard_jobs(const std::vector<ExperimentJob>& jobs, int k, int n) {
  if (n < 1 || k < 1 || k > n) throw std::invalid_argument(fmt::format("shard {}/{}: need 1 <= K <= N", k, n));
  std::vector<ExperimentJob> out;
  for (size_t i = 0; i < jobs.size(); ++i)
    if (static_cast<int>(i % static_cast<size_t>(n)) == k - 1) out.push_back(jobs[i]);
  return out;
}

namespace {

nlohmann::json outcome_json(const JobOutcome& o) {
  return {{"job", o.job.to_json()},
          {"status", o.ok ? "ok" : "failed"},
          {"error", o.error},
          {"seconds", o.seconds},
          {"result", o.result}};
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, 0, "cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, 0, std::string("not valid JSON: ") + e.what());
  }
}

/// One line on stderr: bar over the job weights, counts, the running jobs' notes.
class JobProgress {
 public:
  JobProgress(int total_weight, int jobs, bool enabled)
      : total_(total_weight), jobs_(jobs), enabled_(enabled), start_(std::chrono::steady_clock::now()) {}
  void started(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    notes_.push_back({id, ""});
    draw();
  }
  void note(const std::string& id, const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& n : notes_)
      if (n.first == id) n.second = text;
    draw();
  }
  void finished(const std::string& id, int weight, bool ok) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_weight_ += weight;
    ++done_;
    failed_ += ok ? 0 : 1;
    notes_.erase(std::remove_if(notes_.begin(), notes_.end(), [&](const auto& n) { return n.first == id; }),
                 notes_.end());
    last_draw_ = -1;
    if (enabled_ && !tty_) {  // a log file: one line per job, not a redrawn bar
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      std::cerr << fmt::format("vinav experiment: {}/{} jobs, {} {} ({:.0f} s)\n", done_, jobs_, id,
                               ok ? "done" : "FAILED", t)
                << std::flush;
    }
    draw();
  }
  void finish() {
    if (enabled_ && tty_) std::cerr << "\n";
  }

 private:
  void draw() {
    if (!enabled_ || !tty_) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (last_draw_ >= 0 && t - last_draw_ < 0.2) return;
    last_draw_ = t;
    const int width = 24;
    const int fill = total_ > 0 ? std::min(width, width * done_weight_ / total_) : width;
    std::string running;
    for (const auto& n : notes_) running += " | " + n.first + (n.second.empty() ? "" : " " + n.second);
    std::cerr << fmt::format("\rvinav experiment [{}{}] {}/{} jobs{}  {:.0f} s{}\033[K", std::string(fill, '='),
                             std::string(width - fill, ' '), done_, jobs_,
                             failed_ ? fmt::format(", {} failed", failed_) : "", t, running)
              << std::flush;
  }
  int total_, jobs_;
  bool enabled_;
  bool tty_ = ::isatty(STDERR_FILENO) == 1;  // redraw a bar only on a terminal
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::vector<std::pair<std::string, std::string>> notes_;
  int done_weight_ = 0, done_ = 0, failed_ = 0;
  double last_draw_ = -1;
};

}  // namespace

std::vector<JobOutcome> run_experiment_jobs(const std::vector<ExperimentJob>& jobs, const JobRunner& runner,
                                            const RunJobsOptions& o) {
  namespace fs = std::filesystem;
  std::string why;
  if (!o.settings.IsValid(&why)) throw std::invalid_argument(why);
  if (o.workers < 1) throw std::invalid_argument("--jobs must be at least 1");
  fs::create_directories(o.out_dir / "jobs");
  nlohmann::json plan = {{"settings", o.settings.to_json()}, {"shard", o.shard}, {"jobs", nlohmann::json::array()}};
  for (const auto& j : jobs) plan["jobs"].push_back(j.id);
  write_file_atomically(o.out_dir / "plan.json", plan.dump(2) + "\n");

  // Heaviest first, so that the long jobs do not start last.
  std::vector<size_t> order(jobs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return jobs[a].weight > jobs[b].weight; });
  int total_weight = 0;
  for (const auto& j : jobs) total_weight += j.weight;
  JobProgress progress(total_weight, static_cast<int>(jobs.size()), o.progress);
  std::vector<JobOutcome> outcomes(jobs.size());
  std::atomic<size_t> next{0};
  const int workers = std::min<int>(o.workers, std::max<size_t>(1, jobs.size()));
  auto work = [&] {
    for (size_t n = next++; n < order.size(); n = next++) {
      const ExperimentJob& job = jobs[order[n]];
      JobOutcome& out = outcomes[order[n]];
      out.job = job;
      out.dir = o.out_dir / "jobs" / job.id;
      progress.started(job.id);
      const auto t0 = std::chrono::steady_clock::now();
      try {
        fs::create_directories(out.dir);
        JobContext ctx;
        ctx.dir = out.dir;
        ctx.data_dir = o.data_dir;
        ctx.settings = o.settings;
        ctx.threads = workers > 1 ? 1 : 2;
        ctx.keep_worlds = o.keep_worlds;
        ctx.status = [&progress, id = job.id](const std::string& s) { progress.note(id, s); };
        out.result = runner(job, ctx);
        out.ok = true;
      } catch (const std::exception& e) {
        out.ok = false;
        out.error = e.what();
        out.result = nullptr;
      }
      out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      try {
        write_file_atomically(out.dir / "result.json", outcome_json(out).dump(1) + "\n");
      } catch (const std::exception& e) {
        out.ok = false;
        out.error += std::string(out.error.empty() ? "" : "; ") + "result.json not written: " + e.what();
      }
      progress.finished(job.id, job.weight, out.ok);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < workers; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  progress.finish();
  return outcomes;
}

MergedOutcomes read_experiment_outcomes(const std::vector<std::filesystem::path>& dirs) {
  namespace fs = std::filesystem;
  if (dirs.empty()) throw std::invalid_argument("merge needs at least one experiment folder");
  MergedOutcomes m;
  std::set<std::string> seen;
  std::vector<JobOutcome> found;
  for (size_t d = 0; d < dirs.size(); ++d) {
    const fs::path plan_file = dirs[d] / "plan.json";
    if (!fs::exists(plan_file)) throw InputError(plan_file, 0, "not an experiment folder (no plan.json)");
    const nlohmann::json plan = read_json(plan_file);
    ExperimentSettings s;
    try {
      s = ExperimentSettings::from_json(plan.at("settings"));
      m.shards.push_back(plan.at("shard").get<std::string>());
    } catch (const nlohmann::json::exception& e) {
      throw InputError(plan_file, 0, std::string("bad plan: ") + e.what());
    }
    if (d == 0) {
      m.settings = s;
    } else if (s.to_json() != m.settings.to_json()) {
      throw InputError(plan_file, 0,
                       "settings differ from " + (dirs[0] / "plan.json").string() + ": " + s.to_json().dump() +
                           " vs " + m.settings.to_json().dump() + " (slices of one study must share them)");
    }
    if (!fs::is_directory(dirs[d] / "jobs")) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dirs[d] / "jobs"))
      if (fs::exists(e.path() / "result.json")) files.push_back(e.path() / "result.json");
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      const nlohmann::json j = read_json(f);
      JobOutcome o;
      try {
        o.job = ExperimentJob::from_json(j.at("job"));
        o.ok = j.at("status").get<std::string>() == "ok";
        o.error = j.at("error").get<std::string>();
        o.seconds = j.at("seconds").get<double>();
        o.result = j.at("result");
      } catch (const nlohmann::json::exception& e) {
        throw InputError(f, 0, std::string("bad job result: ") + e.what());
      }
      o.dir = f.parent_path();
      if (seen.insert(o.job.id).second) found.push_back(std::move(o));
    }
  }
  m.planned = plan_experiment(m.settings);
  for (const ExperimentJob& p : m.planned) {
    auto it = std::find_if(found.begin(), found.end(), [&](const JobOutcome& o) { return o.job.id == p.id; });
    if (it == found.end())
      m.missing.push_back(p.id);
    else
      m.outcomes.push_back(*it);
  }
  return m;
}

}  // namespace vinav

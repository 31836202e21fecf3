// vinav simulate slam: Monte-Carlo study of 2-D EKF-SLAM vs AFEKF-SLAM on Bailey & Nieto's simulator (the
// paper's section 8.2), with the paper's Tables 3/4 beside the measured figures.
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_command.h"
#include "commands.h"
#include "shared_data.h"
#include "vinav/eval/report/slam_report.h"
#include "vinav/sensors/errors.h"

namespace vinav::cli {

namespace {

struct SlamArgs {
  std::string filter = "ekf";
  std::string fade = "whole";
  int runs = 50;
  std::uint64_t seed = 1;
  int loops = 0;  // 0: params.yaml
  bool known_association = false;
  std::string out;
  bool quiet = false;
  std::string data, tables;
  double lambda_max = 10.0;
  double rho = 0.95;
  double q_factor = 0.0, r_factor = 0.0;  // 0: params.yaml
  int threads = 0;  // 0: all
  int trace_run = 0;
  double window_s = 10.0;
};

void run_slam(const SlamArgs& a) {
  const std::filesystem::path bailey = find_data_dir(a.data, "bailey_slam");
  const std::filesystem::path tables =
      a.tables.empty() ? (a.data.empty() ? find_data_dir("", "paper_tables") : bailey.parent_path() / "paper_tables")
                       : std::filesystem::path(a.tables);
  SlamStudyData data = load_slam_study_data(bailey, tables);
  if (a.loops > 0) data.sim.loops = a.loops;
  if (a.known_association) data.filter.known_association = true;
  if (a.q_factor > 0.0) data.filter.q_factor = a.q_factor;
  if (a.r_factor > 0.0) data.filter.r_factor = a.r_factor;
  data.filter.fading.mode = a.filter == "afekf" ? FadingOptions::Mode::Single : FadingOptions::Mode::Off;
  data.filter.fading.lambda_max = a.lambda_max;
  data.filter.fading.rho = a.rho;
  if (!slam2d::parse_fade_blocks(a.fade, &data.filter.fade_blocks))
    throw std::invalid_argument("--fade must be whole, vehicle or vehicle-block");
  std::string why;
  if (!data.filter.IsValid(&why)) throw std::invalid_argument("filter options: " + why);
  if (!data.sim.IsValid(&why)) throw std::invalid_argument("simulation options: " + why);

  slam2d::MonteCarloOptions mc;
  mc.runs = a.runs;
  mc.seed = a.seed;
  mc.trace_run = a.out.empty() ? -1 : a.trace_run;
  mc.window_s = a.window_s;
  for (const PaperControlPoint& p : data.paper) mc.control_points.push_back(p.truth);
  if (!mc.IsValid(&why)) throw std::invalid_argument("Monte-Carlo options: " + why);

  std::unique_ptr<tbb::global_control> limit;
  if (a.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.threads);
  const int threads = static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  mc.parallel = threads > 1;

  slam2d::ProgressFn progress;
  if (!a.quiet)
    progress = [tty = isatty(2) != 0](int done, int total) {
      const int tenth = std::max(1, total / 10);
      if (tty)
        std::cerr << "\rsimulate slam: run " << done << " / " << total << (done == total ? "\n" : "") << std::flush;
      else if (done % tenth == 0 || done == total)
        std::cerr << "simulate slam: run " << done << " / " << total << "\n";
    };
  const slam2d::MonteCarloResult result = slam2d::run_monte_carlo(data.world, data.sim, data.filter, mc, progress);
  SlamReportInfo info;
  info.filter_name = a.filter;
  info.fade_blocks = a.fade;
  info.seed = a.seed;
  info.threads = threads;
  print_slam_report(std::cout, data, mc, result, info);
  if (!a.out.empty()) {
    if (!a.quiet) std::cerr << "simulate slam: writing " << a.out << "\n";
    write_slam_outputs(a.out, data, mc, result, info);
    std::cout << "wrote " << a.out << " (summary.json, CSVs" << (result.failed_runs < result.runs ? ", PNG plots" : "")
              << ")\n";
  }
}

}  // namespace

void add_simulate_slam_command(CLI::App& simulate) {
  const auto [cmd, args] = add_command<SlamArgs>(
      simulate, "slam", run_slam,
      "2-D EKF-SLAM vs AFEKF-SLAM Monte-Carlo on Bailey & Nieto's simulator (web map, 35 landmarks): errors at the\n"
      "paper's five control points (Tables 3/4, paper figures beside), vehicle RMSE and N-run average NEES over time\n"
      "with 95 % chi-square bounds, landmark RMSE, association errors, run time; --out writes CSV/JSON and PNG plots.");
  cmd->add_option("--filter", args->filter, "ekf (plain EKF-SLAM) or afekf (adaptive fading)")
      ->check(CLI::IsMember({"ekf", "afekf"}))
      ->capture_default_str();
  cmd->add_option("--fade", args->fade,
                  "afekf: which blocks of the predicted covariance the fading factor scales: whole (all of P), "
                  "vehicle (vehicle block by lambda, its cross-covariances by sqrt(lambda), map block unchanged) or "
                  "vehicle-block (the vehicle block alone, cross-covariances unchanged)")
      ->check(CLI::IsMember({"whole", "vehicle", "vehicle-block"}))
      ->capture_default_str();
  cmd->add_option("--runs", args->runs, "number of Monte-Carlo runs N")->check(CLI::Range(1, 100000))->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of run 0; run r uses seed + r")->capture_default_str();
  cmd->add_option("--loops", args->loops, "passes through the waypoints (default: NUMBER_LOOPS of params.yaml)")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--known-association", args->known_association, "use the true landmark ids instead of gated NN");
  cmd->add_option("--out", args->out, "folder for summary.json, CSVs and the PNG plots of one run");
  cmd->add_flag("--quiet", args->quiet, "no progress on stderr");
  cmd->add_option("--data", args->data,
                  "bailey_slam folder (landmarks.csv, waypoints.csv, params.yaml); default: $VINAV_SHARED_DATA/"
                  "bailey_slam or ../shared/data/bailey_slam next to the checkout");
  cmd->add_option("--tables", args->tables, "paper_tables folder (slam_control_points.csv); default: beside --data");
  cmd->add_option("--lambda-max", args->lambda_max, "afekf: upper clamp of the fading factor")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--rho", args->rho, "afekf: forgetting factor of the innovation covariance estimate")
      ->check(CLI::Range(0.01, 0.999))
      ->capture_default_str();
  cmd->add_option("--q-factor", args->q_factor, "filter control noise = factor x true Q (default: params.yaml)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--r-factor", args->r_factor, "filter observation noise = factor x true R (default: params.yaml)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads, "worker threads for the runs (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--trace-run", args->trace_run, "run drawn in map.png (with --out)")->capture_default_str();
  cmd->add_option("--window", args->window_s, "window [s] of the 'inconsistent from' NEES average")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

}  // namespace vinav::cli

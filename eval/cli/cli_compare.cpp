// `vinav compare RUN_DIR...`: every trajectory of the run folders against groundtruth (or the batch), one table
// per folder and a study table, printed and written as compare.md.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_command.h"
#include "commands.h"
#include "vinav/eval/report/compare.h"
#include "vinav/sensors/atomic_file.h"

namespace vinav::cli {

namespace {

struct CompareCliOptions {
  std::vector<std::string> runs;
  std::string gt, gt_biases, out = "compare.md", align = "se3", nees_gauge = "auto", gt_clock = "auto";
  double delta_s = 1.0, max_dt = 0.02;
  bool quiet = false, no_plots = false;
};

void run_compare(const CompareCliOptions& o) {
  CompareOptions c;
  for (const auto& r : o.runs) c.runs.emplace_back(r);
  c.gt = o.gt;
  c.gt_biases = o.gt_biases;
  const auto align = parse_align_mode(o.align);
  if (!align) throw std::invalid_argument("--align must be se3, sim3, posyaw or none, got '" + o.align + "'");
  c.align = *align;
  const auto gauge = parse_truth_gauge(o.nees_gauge);
  if (!gauge) throw std::invalid_argument("--nees-gauge must be auto, start or none, got '" + o.nees_gauge + "'");
  c.nees_gauge = *gauge;
  if (!parse_reference_clock(o.gt_clock, &c.gt_clock))
    throw std::invalid_argument("--gt-clock must be auto, camera or imu, got '" + o.gt_clock + "'");
  c.rpe_delta_s = o.delta_s;
  c.max_difference_s = o.max_dt;
  if (!o.no_plots) {
    const std::filesystem::path out(o.out);
    c.plot_dir = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
    c.plot_prefix = out.stem().string();
  }
  const std::string md = compare_markdown(compare_runs(c), c);
  std::fputs(md.c_str(), stdout);
  write_file_atomically(o.out, md);
  if (!o.quiet) std::cerr << "vinav compare: wrote " << o.out << "\n";
}

}  // namespace

void add_compare_command(CLI::App& app) {
  const auto [cmd, o] = add_command<CompareCliOptions>(
      app, "compare", run_compare,
      "ATE/RPE of every trajectory in one or more run folders (vo, fused, smoothed, window, window_lag, batch) "
      "against groundtruth — --gt, else the folder's groundtruth.txt, else its batch.tum — one table per folder and "
      "a study table; with the filter and a batch (or window) solution in a folder, the filter-minus-smoother "
      "difference over time and the filter's NEES against the batch (covariance P_filter - P_batch, chi2 bounds; and "
      "over every epoch in the directions P_filter - P_batch informs, naming those dropped); "
      "against a body-frame groundtruth, the pose NEES of the filter and the batch (their covariance tables); "
      "printed and written as Markdown, with PNG plots beside it.");
  cmd->add_option("RUN_DIR", o->runs, "run folders written by `vinav run`")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--gt", o->gt, "reference for every folder: TUM file, or a state CSV (EuRoC state_20hz.csv)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gt-biases", o->gt_biases,
                  "reference biases: a state CSV, or a simulated world's imu_biases.csv (default: --gt when it is a "
                  "state CSV); adds the bias errors of the filter (filter_covariance.csv) and the batch "
                  "(batch_covariance.csv)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--align", o->align, "ATE alignment: se3 (TUM protocol) | sim3 | posyaw | none")
      ->capture_default_str();
  cmd->add_option("--nees-gauge", o->nees_gauge,
                  "how the reference enters the estimators' world for their NEES against it: start (the yaw and "
                  "position of the run's start, the first pose of fused.tum; 4-DOF, the tilt stays an "
                  "error: the world of a visual-odometry run), none (pose fixes already in the world), auto (start "
                  "for visual odometry, else none, from summary.json)")
      ->capture_default_str();
  cmd->add_option("--gt-clock", o->gt_clock,
                  "the reference's clock: camera (a data set's or a simulated world's groundtruth) | imu (a state "
                  "CSV) | auto (imu for a state CSV, else camera); with the run's td (summary.json, t_imu = t_cam + "
                  "td) the camera-clock files (vo.tum, fused_frames.tum) and the IMU-clock ones (fused.tum, batch.tum, "
                  "..., the covariance tables) are each compared with the reference moved onto their clock")
      ->capture_default_str();
  cmd->add_option("--delta", o->delta_s, "RPE delta in seconds")->capture_default_str();
  cmd->add_option("--max-dt", o->max_dt, "association window (s)")->capture_default_str();
  cmd->add_option("--out", o->out, "the Markdown report")->capture_default_str();
  cmd->add_flag("--no-plots", o->no_plots,
                "no PNGs (otherwise <out stem>_<run number>_trajectories.png, _error.png, _filter_vs_batch.png, "
                "_nees_truth.png beside --out)");
  cmd->add_flag("--quiet", o->quiet, "no notes on stderr");
}

}  // namespace vinav::cli

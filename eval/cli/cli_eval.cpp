// `vinav eval`: ATE (always) and RPE (with --delta) of an estimate against groundtruth, as the TUM scripts compute them.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "cli_command.h"
#include "commands.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/tum_trajectory.h"

namespace vinav::cli {

namespace {

struct EvalCliOptions {
  std::string gt_path, est_path, json_path;
  std::string align = "se3";
  double max_dt = 0.02;
  double offset = 0.0;
  double scale = 1.0;
  double delta = 0.0;  ///< 0 = no RPE
  std::string delta_unit = "f";
  bool strict = false;
  bool quiet = false;
};

void run_eval(const EvalCliOptions& o) {
  const std::optional<AlignMode> align = parse_align_mode(o.align);
  if (!align) throw std::invalid_argument("--align must be se3, sim3, posyaw or none, got '" + o.align + "'");
  const std::optional<DeltaUnit> unit = parse_delta_unit(o.delta_unit);
  if (!unit) throw std::invalid_argument("--delta-unit must be f or s, got '" + o.delta_unit + "'");

  TumReadOptions read;
  read.tum_tool_semantics = !o.strict;
  const TumTrajectory gt = read_tum_trajectory(o.gt_path, read);
  const TumTrajectory est = read_tum_trajectory(o.est_path, read);
  if (!o.quiet)
    std::cerr << "vinav eval: " << gt.poses.size() << " groundtruth poses (" << o.gt_path << "), " << est.poses.size()
              << " estimate poses (" << o.est_path << ")\n";

  AteOptions ate_options;
  ate_options.align = *align;
  ate_options.max_difference_s = o.max_dt;
  ate_options.offset_s = o.offset;
  ate_options.scale = o.scale;
  const AteResult ate = compute_ate(gt, est, ate_options);
  std::cout << format_table(ate);

  nlohmann::json j = {{"vinav_version", VINAV_VERSION},
                      {"groundtruth", {{"path", o.gt_path}, {"poses", gt.poses.size()}, {"frame", gt.frame}}},
                      {"estimate", {{"path", o.est_path}, {"poses", est.poses.size()}, {"frame", est.frame}}},
                      {"ate", to_json(ate)}};
  if (o.delta > 0.0) {
    RpeOptions rpe_options;
    rpe_options.delta = o.delta;
    rpe_options.unit = *unit;
    rpe_options.offset_s = o.offset;
    rpe_options.scale = o.scale;
    const RpeResult rpe = compute_rpe(gt, est, rpe_options);
    std::cout << "\n" << format_table(rpe);
    j["rpe"] = to_json(rpe);
  }
  if (!o.json_path.empty()) {
    write_file_atomically(o.json_path, j.dump(2) + "\n");
    if (!o.quiet) std::cerr << "vinav eval: wrote " << o.json_path << "\n";
  }
}

}  // namespace

void add_eval_command(CLI::App& app) {
  const auto [cmd, o] = add_command<EvalCliOptions>(
      app, "eval", run_eval,
      "ATE (always) and RPE (with --delta) of an estimate against groundtruth, exactly as TUM's evaluate_ate.py and "
      "evaluate_rpe.py --fixed_delta compute them. Both files are TUM trajectories (t tx ty tz qx qy qz qw), read "
      "as the scripts read them (sorted; a repeated stamp: the later line wins) unless --strict.");
  cmd->add_option("--gt", o->gt_path, "Groundtruth TUM trajectory")->required()->check(CLI::ExistingFile);
  cmd->add_option("--est", o->est_path, "Estimated TUM trajectory")->required()->check(CLI::ExistingFile);
  cmd->add_option("--align", o->align, "ATE alignment of the estimate: se3 (evaluate_ate.py), sim3, posyaw, none")
      ->capture_default_str();
  cmd->add_option("--max-dt", o->max_dt, "ATE association window |t_gt - (t_est + offset)| < max-dt, seconds")
      ->capture_default_str();
  cmd->add_option("--offset", o->offset, "Time offset added to the estimate stamps, seconds (ATE and RPE)")
      ->capture_default_str();
  cmd->add_option("--scale", o->scale, "Scale applied to the estimate positions before comparison")
      ->capture_default_str();
  cmd->add_option("--delta", o->delta,
                  "RPE step (evaluate_rpe.py --fixed_delta --delta); RPE is computed only when this is given")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--delta-unit", o->delta_unit, "RPE delta unit: f (frames of the estimate) or s (seconds)")
      ->capture_default_str();
  cmd->add_option("--json", o->json_path, "Also write the results as JSON to this file (atomically)");
  cmd->add_flag("--strict", o->strict, "Reject unsorted or repeated stamps instead of reading as the TUM scripts");
  cmd->add_flag("--quiet", o->quiet, "No progress messages on stderr");
}

}  // namespace vinav::cli

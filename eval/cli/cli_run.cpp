// `vinav run`: RGB-D visual odometry over a TUM folder into a run folder, optionally fused with an IMU log;
// or IMU + pose fixes without images. Flags -> RunConfig (load_run_config) -> run_pipeline -> plots and results.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli_command.h"
#include "commands.h"
#include "fusion_options.h"
#include "vinav/eval/config/run_config.h"
#include "vinav/eval/report/fusion_plot.h"
#include "vinav/eval/report/trajectory_plot.h"
#include "vinav/eval/run/run_folder.h"
#include "vinav/eval/run/run_pipeline.h"

namespace vinav::cli {

namespace {

struct RunCliOptions {
  std::string dataset, config, camera, calibration, method, out;
  std::vector<std::string> drop_frames;
  int max_frames = 0;
  bool skip_bad = false;
  bool quiet = false;
  bool single_thread = false;
  FusionFlags fusion;
  CLI::App* app = nullptr;  ///< the subcommand, to ask which flags were given
};

/// Messages for a person go to stderr unless --quiet; results go to stdout.
struct Messages {
  bool quiet = false;
  void operator()(const std::string& s) const {
    if (!quiet) std::cerr << "vinav run: " << s << "\n";
  }
};

RunConfig build_config(const RunCliOptions& o) {
  if (o.dataset.empty() && o.fusion.poses.empty())
    throw std::invalid_argument("vinav run needs --dataset TUM_DIR (visual odometry) or --imu IMU.csv --poses FIXES.tum");
  if (!o.fusion.poses.empty() && o.fusion.imu.empty())
    throw std::invalid_argument("--poses needs --imu: the fixes are fused with an IMU log");
  if (!o.dataset.empty() && !o.fusion.poses.empty())
    throw std::invalid_argument("--dataset and --poses exclude each other: fuse either the VO or the fixes");
  RunConfigFiles files;
  files.dataset = o.dataset;
  files.pipeline = o.config;
  files.camera = o.camera;
  files.imu_noise = o.fusion.imu_config;
  files.calibration = o.calibration;
  files.method = o.method;
  return load_run_config(files, [&](RunConfig& c) {
    c.max_frames = o.max_frames;
    c.skip_bad = o.skip_bad;
    c.pipelined = !o.single_thread;
    for (const std::string& w : o.drop_frames) c.drop_frames.push_back(parse_time_window(w));
    apply_fusion_flags(*o.app, o.fusion, c);
    // A `vinav live --record` folder carries its IMU log too: fused unless --imu names another.
    const std::filesystem::path recorded_imu = c.dataset / "imu.csv";
    if (!c.dataset.empty() && c.imu.empty() && std::filesystem::exists(c.dataset / "recording.json") &&
        std::filesystem::exists(recorded_imu))
      c.imu = recorded_imu;
  });
}

/// Which files the configuration came from, on stderr.
void say_sources(const RunConfig& c, const Messages& say) {
  for (const ConfigSource& s : c.sources) {
    if (s.role == "config_include") continue;
    if (s.role == "calibration" && c.dataset.empty()) continue;  // fixes are in the body frame already
    if (s.role == "imu_noise" && c.imu.empty()) continue;
    say(s.role + ": " + (s.path.empty() ? s.origin : s.path.string() + " (" + s.origin + ")"));
  }
  if (!c.dataset.empty() && !c.has_camera)
    say("no camera file (--camera, --config, DATASET/camera.yaml): TUM fr1 needs --camera config/cameras/tum_fr1.yaml");
}

void print_metrics(const char* what, const nlohmann::json& metrics) {
  if (metrics.is_null()) return;
  const auto& ate = metrics["ate"];
  std::printf("%sATE RMSE %.4f m (max %.4f m, %d pairs, se3 alignment)\n", what, ate["trans_m"]["rmse"].get<double>(),
              ate["trans_m"]["max"].get<double>(), ate["compared_pose_pairs"].get<int>());
  if (!metrics["rpe_1s"].is_null()) {
    const auto& rpe = metrics["rpe_1s"];
    std::printf("%sRPE 1 s: %.4f m / %.3f deg RMSE (%d pairs)\n", what, rpe["trans_m"]["rmse"].get<double>(),
                rpe["rot_deg"]["rmse"].get<double>(), rpe["compared_pose_pairs"].get<int>());
  }
}

/// trajectory.png: truth, VO, fused (when fused), the --drop-frames outages.
void plot_trajectory(const RunConfig& c, const RunOutput& out, const std::filesystem::path& png) {
  TrajectoryPlotData d;
  d.truth = out.vo->groundtruth->poses;
  d.vo = out.vo->trajectory();
  if (out.fusion) d.fused = out.fusion->fused_frames;
  for (const TimeWindow& w : c.drop_frames)
    d.outages.emplace_back(out.vo->first_frame_t + static_cast<Timestamp>(w.t0_s * 1e9),
                           out.vo->first_frame_t + static_cast<Timestamp>(w.t1_s * 1e9));
  d.title = "vinav run: " + c.dataset.filename().string() + ", method " + c.method + (out.fusion ? ", fused" : "");
  plot_trajectory_topdown(png, d);
}

void run_command(RunCliOptions& o) {
  const Messages say{o.quiet};
  const RunConfig config = build_config(o);
  say_sources(config, say);
  ProgressBar bar("vinav run", !o.quiet);
  int failed = 0;
  RunObserver observer;
  observer.note = say;
  observer.frame = [&](const VoFrameResult& f, int i, int total) {
    failed += f.ok() ? 0 : 1;
    bar.update(i + 1, total, failed > 0 ? std::to_string(failed) + " failed" : "");
    if (i + 1 == total) bar.finish();  // before the fusion's notes
  };
  RunOutput out;
  try {
    out = run_pipeline(config, o.out, observer);
  } catch (...) {
    bar.finish();
    throw;
  }
  bar.finish();
  const std::filesystem::path dir = o.out;
  if (out.vo) {
    const VoRunResult& run = *out.vo;
    std::printf("vinav run: %zu frames, %d failed, %d keyframes, %.1f s (%.1f frames/s)\n", run.frames.size(),
                run.failed(), out.summary["counts"]["keyframes"].get<int>(), run.wall_s,
                run.wall_s > 0 ? run.frames.size() / run.wall_s : 0.0);
    if (run.dropped_frames > 0) std::printf("  dropped %d frames (--drop-frames)\n", run.dropped_frames);
    if (const int restarts = out.summary["counts"]["restarts"].get<int>(); restarts > 0)
      std::printf("  tracking lost and restarted %dx (vo.restart_after_*)\n", restarts);
    for (const auto& [reason, n] : run.failure_reasons()) std::printf("  failed %dx: %s\n", n, reason.c_str());
    print_metrics("", out.vo_metrics);
    if (out.vo_metrics.is_null() && !out.metrics_note.empty()) say("no metrics (" + out.metrics_note + ")");
  }
  if (out.fusion) {
    plot_filter_epochs(dir / "filter.png", out.fusion->epoch_reports, out.fusion->plot_title);
    print_metrics("fused_frames.tum: ", out.fused_metrics);
  }
  if (out.vo && out.vo->groundtruth) plot_trajectory(config, out, dir / "trajectory.png");
  say("wrote " + o.out);
}

}  // namespace

void add_run_command(CLI::App& app) {
  const auto [cmd, o] = add_command<RunCliOptions>(
      app, "run", run_command,
      "Visual odometry over a TUM RGB-D folder into a run folder (vo.tum, frames.csv, summary.json); prints ATE and "
      "RPE (1 s) when the folder has groundtruth.txt. With --imu, the VO is fused with an IMU log; with --imu and "
      "--poses (no --dataset), pose fixes are fused instead of images. The configuration is built in this order: "
      "defaults, --config, the data set's own camera.yaml / imu.yaml / calibration.yaml (for what --config does "
      "not set), --camera / --imu-config / --calibration, then the other flags.");
  o->app = cmd;
  cmd->add_option("--dataset", o->dataset,
                  "TUM RGB-D folder (rgb.txt, depth.txt, optional groundtruth.txt, camera.yaml, imu.yaml, "
                  "calibration.yaml)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--config", o->config,
                  "pipeline YAML (config/pipelines/default.yaml: camera, calibration, imu, features, vo, filter, "
                  "coupling, fusion, alignment); flags given on the command line override its values")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera", o->camera,
                  "camera YAML (e.g. config/cameras/tum_fr1.yaml); beats --config's and the data set's camera.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--calibration", o->calibration,
                  "camera-IMU calibration YAML (T_b_c, td_s), or 'identity'; beats --config's and the data set's "
                  "calibration.yaml. Fusing the VO needs one of them.");
  std::string methods;
  for (const auto& m : vo_method_names()) methods += (methods.empty() ? "" : "|") + m;
  cmd->add_option("--method", o->method, "VO preset: " + methods + " (default: default, or --config's method)");
  cmd->add_option("--max-frames", o->max_frames, "process only the first N frames (0 = all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--drop-frames", o->drop_frames,
                  "T0:T1 (seconds from the first frame, repeatable): frames inside are not given to the VO "
                  "(a visual outage; counted in summary.json)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_flag("--skip-bad", o->skip_bad,
                "skip and count bad records (images, lists, IMU log, fixes) instead of stopping");
  cmd->add_flag("--single-thread", o->single_thread,
                "decode, extract and track every frame in turn on this thread (no workers running ahead)");
  cmd->add_flag("--quiet", o->quiet, "no progress or notes on stderr (results still on stdout)");
  cmd->add_option("--out", o->out, "output run folder (created if needed)")->required();
  add_fusion_options(*cmd, o->fusion);
}

}  // namespace vinav::cli

// `vinav run`: RGB-D visual odometry over a TUM folder into a run folder, optionally fused with an IMU log;
// or IMU + pose fixes without images.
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
#include "vinav/eval/report/fusion_plot.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/run/fusion_run.h"
#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/run/run_folder.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/atomic_file.h"

namespace vinav::cli {

namespace {

struct RunCliOptions {
  std::string dataset, config, camera, method, out;
  int max_frames = 0;
  bool skip_bad = false;
  bool quiet = false;
  bool single_thread = false;
  FusionCliOptions fusion;
};

// The fusion part of the run, then its filter.png.
void fuse_and_plot(const FusionCliOptions& options, const std::filesystem::path& out,
                   const std::vector<PoseMeasurement>* vo, const CameraImuCalibration& calibration) {
  const FusionRunSummary s = run_fusion(options, out, vo, calibration);
  plot_filter_epochs(out / "filter.png", s.epoch_reports, s.plot_title);
}

// A `vinav live --record` folder carries its own camera.yaml, calibration.yaml and imu.csv: used unless a flag or
// the pipeline file says otherwise, so that the recording replays with no flags.
void use_recording_files(const std::filesystem::path& dir, const VoRunConfig& config, RunCliOptions* o,
                         CameraImuCalibration* calibration) {
  auto say = [&](const std::string& what) {
    if (!o->quiet) std::cerr << "vinav run: " << what << " (a vinav live recording)\n";
  };
  if (o->camera.empty() && !config.has_camera && std::filesystem::exists(dir / "camera.yaml")) {
    o->camera = (dir / "camera.yaml").string();
    say("camera from " + o->camera);
  }
  if (o->config.empty() && std::filesystem::exists(dir / "calibration.yaml")) {
    *calibration = load_calibration(dir / "calibration.yaml");
    if (!o->fusion.given.count("--td")) o->fusion.td_s = calibration->td_s;
    say("camera-IMU calibration from " + (dir / "calibration.yaml").string());
  }
  if (o->fusion.imu_path.empty() && std::filesystem::exists(dir / "imu.csv")) {
    o->fusion.imu_path = (dir / "imu.csv").string();
    say("fusing with " + o->fusion.imu_path);
  }
}

void run_vo_and_fusion(RunCliOptions& o) {
  namespace fs = std::filesystem;
  o.fusion.quiet = o.quiet;
  if (o.dataset.empty() && o.fusion.poses_path.empty())
    throw std::invalid_argument("vinav run needs --dataset TUM_DIR (visual odometry) or --imu IMU.csv --poses FIXES.tum");
  if (!o.fusion.poses_path.empty() && o.fusion.imu_path.empty())
    throw std::invalid_argument("--poses needs --imu: the fixes are fused with an IMU log");
  if (!o.dataset.empty() && !o.fusion.poses_path.empty())
    throw std::invalid_argument("--dataset and --poses exclude each other: fuse either the VO or the fixes");
  if (!o.method.empty()) {
    bool known = false;
    for (const auto& m : vo_method_names()) known |= m == o.method;
    if (!known) throw std::invalid_argument("unknown --method '" + o.method + "'");
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec || !fs::is_directory(o.out)) throw InputError(o.out, 0, "cannot create the output folder: " + ec.message());

  // One pipeline file for both parts: VO sections for the VO, the imu/filter/coupling/fusion/alignment ones for
  // the fusion (whose flags override them only where given).
  VoRunConfig config = default_vo_run_config(o.method.empty() ? "default" : o.method);
  if (!o.config.empty()) {
    config = load_vo_run_config(o.config, o.method);
    o.fusion.base = config.fusion;
    o.fusion.base_alignment = config.alignment;
  }
  CameraImuCalibration calibration;
  if (!o.dataset.empty()) {
    std::vector<RunInput> inputs = {{"dataset", o.dataset, false}};
    for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt"})
      if (fs::exists(fs::path(o.dataset) / f)) inputs.push_back({f, fs::path(o.dataset) / f, false});
    if (!o.config.empty()) {
      inputs.push_back({"config", config.sources[0], true});
      for (size_t i = 1; i < config.sources.size(); ++i) inputs.push_back({"config_include", config.sources[i], true});
    }
    calibration = config.calibration;
    if (fs::exists(fs::path(o.dataset) / "recording.json")) use_recording_files(o.dataset, config, &o, &calibration);
    VoRunOptions ro;
    ro.dataset = o.dataset;
    ro.features = config.features;
    ro.vo = config.vo;
    ro.max_frames = o.max_frames;
    ro.skip_bad = o.skip_bad;
    ro.pipelined = !o.single_thread;
    if (!o.camera.empty()) {
      ro.camera = load_camera(o.camera);
      inputs.push_back({"camera", o.camera, true});
    } else if (config.has_camera) {
      ro.camera = config.camera;
    } else if (!o.quiet) {
      std::cerr << "vinav run: no --camera and no camera in --config: using '" << ro.camera.name
                << "' (no distortion); TUM fr1 needs --camera config/cameras/tum_fr1.yaml\n";
    }
    const std::string method = o.method.empty() ? config.method : o.method;
    FramesCsvWriter csv(fs::path(o.out) / "frames.csv");
    ProgressBar bar("vinav run", !o.quiet);
    int failed = 0;
    const VoRunResult run = run_visual_odometry(ro, [&](const VoFrameResult& f, int i, int total) {
      csv.append(f);
      failed += f.ok() ? 0 : 1;
      bar.update(i + 1, total, failed > 0 ? std::to_string(failed) + " failed" : "");
    });
    bar.finish();
    write_vo_trajectory(fs::path(o.out) / "vo.tum", run,
                        "vinav " VINAV_VERSION " visual odometry, method " + method + ", T_w_c of the colour camera");
    std::string note;
    const nlohmann::json metrics = vo_metrics_json(run, &note);
    nlohmann::json summary = vo_summary_json(run, inputs, method, ro, metrics);
    if (!note.empty()) summary["metrics_note"] = note;
    write_file_atomically(fs::path(o.out) / "summary.json", summary.dump(2) + "\n");

    std::printf("vinav run: %zu frames, %d failed, %d keyframes, %.1f s (%.1f frames/s)\n", run.frames.size(),
                run.failed(), summary["counts"]["keyframes"].get<int>(), run.wall_s,
                run.wall_s > 0 ? run.frames.size() / run.wall_s : 0.0);
    for (const auto& [reason, n] : run.failure_reasons()) std::printf("  failed %dx: %s\n", n, reason.c_str());
    if (!metrics.is_null()) {
      const auto& ate = metrics["ate"];
      std::printf("ATE RMSE %.4f m (max %.4f m, %d pairs, se3 alignment)\n", ate["trans_m"]["rmse"].get<double>(),
                  ate["trans_m"]["max"].get<double>(), ate["compared_pose_pairs"].get<int>());
      if (!metrics["rpe_1s"].is_null()) {
        const auto& rpe = metrics["rpe_1s"];
        std::printf("RPE 1 s: %.4f m / %.3f deg RMSE (%d pairs)\n", rpe["trans_m"]["rmse"].get<double>(),
                    rpe["rot_deg"]["rmse"].get<double>(), rpe["compared_pose_pairs"].get<int>());
      }
    } else if (!note.empty() && !o.quiet) {
      std::cerr << "vinav run: no metrics (" << note << ")\n";
    }
    if (!o.fusion.imu_path.empty()) {
      const std::vector<PoseMeasurement> vo =
          o.fusion.coupling_mode() == CouplingOptions::Mode::Relative ? run.relative_measurements()
                                                                       : run.absolute_measurements();
      fuse_and_plot(o.fusion, o.out, &vo, calibration);
    }
  } else {
    fuse_and_plot(o.fusion, o.out, nullptr, calibration);
  }
  if (!o.quiet) std::cerr << "vinav run: wrote " << o.out << "\n";
}

}  // namespace

void add_run_command(CLI::App& app) {
  const auto [cmd, o] = add_command<RunCliOptions>(
      app, "run", run_vo_and_fusion,
      "Visual odometry over a TUM RGB-D folder into a run folder (vo.tum, frames.csv, summary.json); prints ATE and "
      "RPE (1 s) when the folder has groundtruth.txt. With --imu, the VO is fused with an IMU log; with --imu and "
      "--poses (no --dataset), pose fixes are fused instead of images.");
  cmd->add_option("--dataset", o->dataset, "TUM RGB-D folder (rgb.txt, depth.txt, optional groundtruth.txt)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--config", o->config,
                  "pipeline YAML (config/pipelines/default.yaml: camera, calibration, imu, features, vo, filter, "
                  "coupling, fusion, alignment); fusion flags given on the command line override its values")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera", o->camera, "camera YAML (e.g. config/cameras/tum_fr1.yaml); overrides --config's")
      ->check(CLI::ExistingFile);
  std::string methods;
  for (const auto& m : vo_method_names()) methods += (methods.empty() ? "" : "|") + m;
  cmd->add_option("--method", o->method, "VO preset: " + methods + " (default: default, or --config's method)");
  cmd->add_option("--max-frames", o->max_frames, "process only the first N frames (0 = all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--skip-bad", o->skip_bad, "skip and count bad records and unreadable images instead of stopping");
  cmd->add_flag("--single-thread", o->single_thread, "decode, extract and track every frame in turn on this thread (no workers running ahead)");
  cmd->add_flag("--quiet", o->quiet, "no progress or notes on stderr (results still on stdout)");
  cmd->add_option("--out", o->out, "output run folder (created if needed)")->required();
  add_fusion_options(*cmd, o->fusion);
}

}  // namespace vinav::cli

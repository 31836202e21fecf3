// `vinav live`: a live robot run from a Kinect (libfreenect) and optionally an IMU (Xsens MT or CSV lines), with
// a status line, a run folder, an optional recording, and a clean stop on SIGINT / SIGTERM.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#include "cli_command.h"
#include "commands.h"
#include "vinav/eval/config/config.h"
#include "vinav/eval/config/kinect_config.h"
#include "vinav/eval/config/run_config.h"
#include "vinav/eval/run/fusion_run.h"
#include "kinect_counts.h"
#include "vinav/eval/run/live_run.h"
#include "vinav/eval/run/vo_run.h"
#include "vinav/sensors/live/imu_stream.h"
#include "vinav/sensors/live/kinect_source.h"

namespace vinav::cli {

namespace {

// The one process-wide flag a signal handler may touch (async-signal-safe: a lock-free atomic store).
std::atomic<bool> g_stop_requested{false};
extern "C" void on_stop_signal(int) { g_stop_requested.store(true); }

struct LiveCliOptions {
  bool kinect = false;
  int kinect_index = 0;
  std::string imu, config, out, method, calibration;
  bool record = false, quiet = false, csv_host_stamps = false;
  int max_frames = 0, queue = 2, pair_gap_ms = 20;
  double duration_s = 0, max_lag_s = 2.0;
};

/// The pipeline file's `kinect:` overrides on top of the default Kinect v1 calibration, checked as a whole.
void apply_kinect_overrides(const std::string& file, live::KinectCalibration* c) {
  const KinectOverrides k = load_kinect_overrides(file);
  if (k.ir) c->ir = *k.ir;
  if (k.T_rgb_ir) c->T_rgb_ir = *k.T_rgb_ir;
  if (k.disparity) c->disparity = *k.disparity;
  std::string why;
  if (!c->IsValid(&why)) throw InputError(file, 0, "key 'kinect': the Kinect calibration it gives is invalid: " + why);
}

void run_live_command(const LiveCliOptions& a) {
  if (!a.kinect) throw std::invalid_argument("vinav live needs a camera: --kinect (the only live camera so far)");
  live::KinectOptions ko;
  ko.device_index = a.kinect_index;
  ko.max_pair_gap = std::chrono::milliseconds(a.pair_gap_ms);
  // The driver's queue is the first place a slow consumer loses frames: it holds as many as the pipeline's.
  ko.queue_capacity = static_cast<std::size_t>(a.queue);
  LiveRunOptions ro;
  // The same loader as `vinav run` (defaults, --config, --calibration, --method), so that `vinav run --dataset` on
  // the recording, which carries the camera and calibration files, reproduces the live trajectory.
  RunConfigFiles files;
  files.pipeline = a.config;
  files.calibration = a.calibration;
  files.method = a.method;
  files.live_imu = !a.imu.empty();  // the loader's calibration rule covers the live IMU
  const RunConfig config = load_run_config(files);
  const PipelineConfig& p = config.pipeline;
  // The colour camera: the Kinect v1 calibration's, or the pipeline file's camera (registration targets it).
  if (config.has_camera) ko.calibration.rgb = p.camera;
  if (!a.config.empty()) apply_kinect_overrides(a.config, &ko.calibration);
  ro.pipeline.camera = ko.calibration.rgb;
  ro.pipeline.features = p.features;
  ro.pipeline.vo = p.vo;
  ro.pipeline.fusion = p.fusion;  // its coupling carries the calibration (load_run_config keeps them equal)
  if (p.fusion.zupt || p.fusion.ground_vehicle)
    std::cerr << "vinav live: fusion.zupt and fusion.ground_vehicle are offline-only (vinav run); not applied live\n";
  ro.pipeline.fusion.zupt = false;
  ro.pipeline.fusion.ground_vehicle = false;
  ro.pipeline.fusion.smooth = false;
  ro.pipeline.alignment = p.alignment;
  ro.calibration = p.calibration;
  ro.pipeline.frame_queue = static_cast<std::size_t>(a.queue);
  ro.pipeline.max_lag_s = a.max_lag_s;
  ro.pipeline.batch_start_span_s = config.init_span_s;
  ro.out = a.out;
  ro.record = a.record;
  ro.max_frames = a.max_frames;
  ro.duration_s = a.duration_s;
  ro.status_line = !a.quiet;

  live::HostClock clock;
  std::unique_ptr<live::ImuStream> imu;
  if (!a.imu.empty()) {
    live::ImuStreamOptions io;
    io.csv_host_stamps = a.csv_host_stamps;
    io.xsens.output_rate_hz = ro.pipeline.fusion.filter.imu.rate_hz;
    imu = live::open_imu_stream(a.imu, clock, io);
  }
  live::KinectSource kinect(ko, clock);

  LiveSources sources;
  sources.camera_name = "Kinect " + std::to_string(a.kinect_index);
  sources.camera_counts = [&kinect] { return to_json(kinect.stats()); };
  sources.camera = [&](LiveFrame* f, std::vector<std::pair<Timestamp, Vec3>>* accel, std::chrono::milliseconds timeout) {
    auto take_accel = [&] {
      std::vector<live::KinectAccelSample> samples;
      kinect.take_accel(&samples);
      for (const auto& s : samples) accel->emplace_back(s.t, s.accel);
    };
    live::KinectFrame k;
    live::KinectSource::Status status;
    try {
      status = kinect.next(&k, timeout);
    } catch (...) {
      take_accel();  // the readings taken before the device failed
      throw;
    }
    take_accel();
    switch (status) {
      case live::KinectSource::Status::Timeout: return SourceRead::Timeout;
      case live::KinectSource::Status::Ended: return SourceRead::End;
      case live::KinectSource::Status::Frame: break;
    }
    *f = LiveFrame{k.t_rgb, k.t_depth, std::move(k.bgr), std::move(k.depth)};
    return SourceRead::Data;
  };
  if (imu) {
    sources.imu_name = imu->name();
    sources.imu = [&](ImuSample* s, std::chrono::milliseconds timeout) {
      switch (imu->next(s, timeout)) {
        case live::ImuStream::Status::Sample: return SourceRead::Data;
        case live::ImuStream::Status::Timeout: return SourceRead::Timeout;
        case live::ImuStream::Status::End: return SourceRead::End;
      }
      return SourceRead::End;
    };
  }

  g_stop_requested = false;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  const LiveRunResult r = run_live(ro, sources, g_stop_requested);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  kinect.stop();

  const LiveCounts& c = r.status.counts;
  // Apart, as summary.json keeps them: frames the pipeline dropped (counts), and before it, in the driver, pairs
  // dropped from its queue and images that found no partner (source_counts.camera, taken when the run ended).
  const nlohmann::json& driver = r.summary["source_counts"]["camera"];
  std::printf(
      "vinav live: %llu frames processed, %llu failed; dropped: %llu by the pipeline, %llu in the driver's queue, "
      "%llu images unpaired; %llu IMU samples; ended: %s\n",
      static_cast<unsigned long long>(c.frames_processed), static_cast<unsigned long long>(c.frames_failed),
      static_cast<unsigned long long>(c.frames_dropped),
      static_cast<unsigned long long>(driver["dropped_in_driver_queue"].get<std::uint64_t>()),
      static_cast<unsigned long long>(driver["unpaired_images"].get<std::uint64_t>()),
      static_cast<unsigned long long>(c.imu_in), r.ended.c_str());
  const auto& lat = r.summary["latency"]["ms_latency"];
  if (!lat.is_null())
    std::printf("latency arrival -> pose: median %.1f ms, p99 %.1f ms\n", lat["median"].get<double>(),
                lat["p99"].get<double>());
  if (!a.quiet) std::cerr << "vinav live: wrote " << a.out << (a.record ? " (recording in recording/)" : "") << "\n";
  if (r.device_failed)
    throw std::runtime_error(r.ended + " (everything received up to then is in " + a.out + ")");
}

}  // namespace

void add_live_command(CLI::App& app) {
  const auto [cmd, o] = add_command<LiveCliOptions>(
      app, "live", run_live_command,
      "A live run: Kinect frames (libfreenect; depth registered to the colour camera by vinav) through the visual "
      "odometry, fused with a live IMU when --imu is given; a status line on stderr, the run folder written while "
      "running (vo.tum, frames.csv, latency.csv, fused.tum, summary.json), --record for a TUM-layout recording that "
      "`vinav run --dataset` replays. Ctrl-C (SIGINT) or SIGTERM stops it cleanly.");
  cmd->add_flag("--kinect", o->kinect, "capture from a Kinect v1 through libfreenect");
  cmd->add_option("--kinect-index", o->kinect_index, "which Kinect (libfreenect's device index)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--pair-gap", o->pair_gap_ms,
                  "ms: a colour and a depth image closer than this in host time are a frame (TUM associates at 20)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--imu", o->imu,
                  "live IMU: xsens:PORT[@BAUD] (Xsens MT, MTData2), csv:- (IMU CSV lines on stdin), csv:PORT[@BAUD] "
                  "or csv:FILE (a serial port, named pipe or file); default baud 115200");
  cmd->add_flag("--csv-host-stamps", o->csv_host_stamps,
                "stamp CSV lines with their arrival time instead of the stamp they carry");
  cmd->add_option("--config", o->config,
                  "pipeline YAML (camera, calibration, imu, features, vo, filter, coupling, alignment)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--method", o->method, "VO preset (as vinav run --method)");
  cmd->add_option("--calibration", o->calibration,
                  "camera-IMU calibration: a calibration YAML, or 'identity' (needed with --imu unless --config has one)");
  cmd->add_option("--out", o->out, "run folder (created)")->required();
  cmd->add_flag("--record", o->record, "also record everything that comes in to OUT/recording (TUM layout + imu.csv)");
  cmd->add_option("--frames", o->max_frames, "stop after N camera frames (0: until stopped)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--duration", o->duration_s, "stop after S seconds (0: until stopped)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--queue", o->queue, "frames waiting for the front end; when full the oldest is dropped")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-lag", o->max_lag_s, "seconds the filter waits for a late visual update")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "no status line");
}

}  // namespace vinav::cli

// `vinav live` as a library call: camera and IMU sources read on their own threads, the live pipeline, the run
// folder written while running (vo.tum, frames.csv, latency.csv, fused.tum appended and flushed), an optional
// recording (live_recorder.h), a status line, and summary.json with how the run ended.
//
// Sources are callables so that a Kinect, a fakenect replay or a recorded folder served in real time share this
// code. A source that throws (a device unplugged, fakenect at the end of its recording) ends the run cleanly:
// everything received is processed, flushed, and the reason is written to summary.json ("ended").
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vinav/eval/run/live_pipeline.h"
#include "vinav/sensors/imu_params.h"

namespace vinav {

enum class SourceRead { Data, Timeout, End };

struct LiveSources {
  /// Next camera frame (blocking up to timeout). May append accelerometer readings (t, m/s²) to *accel.
  std::function<SourceRead(LiveFrame*, std::vector<std::pair<Timestamp, Vec3>>* accel, std::chrono::milliseconds)>
      camera;
  /// Next IMU sample; empty when there is no IMU.
  std::function<SourceRead(ImuSample*, std::chrono::milliseconds)> imu;
  std::string camera_name = "camera", imu_name;
  /// The camera driver's own counts (images received, pairs, dropped before the pipeline saw them), for
  /// summary.json["source_counts"]; empty when the source keeps none.
  std::function<nlohmann::json()> camera_counts;
};

struct LiveRunOptions {
  LivePipelineOptions pipeline;
  std::filesystem::path out;              ///< the run folder
  bool record = false;                    ///< also write out/recording (TUM layout + imu.csv + yaml)
  CameraImuCalibration calibration;       ///< written to the recording (the pipeline's coupling uses its own copy)
  int max_frames = 0;                     ///< stop after this many camera frames (0: no limit)
  double duration_s = 0;                  ///< stop after this long (0: no limit)
  bool status_line = true;                ///< a status line on stderr twice a second
  bool IsValid(std::string* error) const;
};

struct LiveRunResult {
  std::string ended;                      ///< "stopped by signal", "frame limit", the device's error message, ...
  bool device_failed = false;             ///< a source threw (unplugged, end of a replay)
  LiveStatus status;
  nlohmann::json summary;                 ///< what summary.json holds
};

/// Runs until stop becomes true, a limit is reached, or a source ends or fails. Throws InputError when the run
/// folder cannot be written, std::invalid_argument for invalid options, and a worker's error (filter divergence).
LiveRunResult run_live(const LiveRunOptions& options, const LiveSources& sources, const std::atomic<bool>& stop);

}  // namespace vinav

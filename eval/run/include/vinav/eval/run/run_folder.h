// The run folder of `vinav run`: frames.csv (appended, flushed per record), the summary.json parts, progress bar.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vinav/eval/run/vo_run.h"

namespace vinav {

/// The exact header of frames.csv (DESIGN.md "Formats").
const char* frames_csv_header();
/// One row of frames.csv for a frame (reason quoted as CSV when it holds a comma or quote).
std::string frames_csv_row(const VoFrameResult& frame);

/// Writes frames.csv: the header at construction, then one row per append(), flushed each time so a run that is
/// stopped leaves every finished frame on disk. Throws InputError when the file cannot be created or written.
class FramesCsvWriter {
 public:
  explicit FramesCsvWriter(const std::filesystem::path& path);
  void append(const VoFrameResult& frame);
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

/// Median and 99th percentile (nearest rank) of each stage's ms over the frames, plus the frame rate.
nlohmann::json stage_timings_json(const std::vector<VoFrameResult>& frames);

/// The inputs of a run for summary.json: data set files, IMU log, fixes, state file and every configuration
/// source, each with its size, configuration files with their FNV-1a hash.
nlohmann::json run_inputs_json(const RunConfig& config);

/// The effective configuration for summary.json: {"pipeline": to_yaml of it (loads back to the same config),
/// "run": the run's own settings (method, max_frames, skip_bad, drop_frames, ...)}.
nlohmann::json run_config_json(const RunConfig& config);

/// The VO part of summary.json: method, counts (frames, failed frames by reason, keyframes, dropped frames,
/// skipped records), timings.
nlohmann::json vo_summary_json(const VoRunResult& run, const RunConfig& config);

/// ATE (SE(3) alignment, 0.02 s association) and RPE with a 1 s fixed delta of a trajectory against the
/// groundtruth, as JSON {"ate": ..., "rpe_1s": ...}; null when there are too few poses (the reason goes to *note).
nlohmann::json trajectory_metrics_json(const TumTrajectory& groundtruth, const std::vector<StampedPose>& estimate,
                                       std::string* note = nullptr);

/// A one-line progress bar on stderr: "[=====>    ] 120/300 frames  4.2 fps  ETA 43 s", redrawn at most 10×/s.
class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  void update(int done, int total, const std::string& extra = "");
  void finish();

 private:
  std::string label_;
  bool enabled_;
  double start_s_ = 0, last_s_ = -1;
  bool drawn_ = false;
};

}  // namespace vinav

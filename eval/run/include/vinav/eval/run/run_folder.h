// The run folder of `vinav run`: frames.csv (appended, flushed per record), vo.tum and summary.json (atomic).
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

/// An input file of a run, for summary.json.
struct RunInput {
  std::string role;                ///< "dataset", "rgb.txt", "config", "camera", ...
  std::filesystem::path path;
  bool hash = false;               ///< add the FNV-1a config hash (config files)
};

/// Median and 99th percentile (nearest rank) of each stage's ms over the frames, plus the frame rate.
nlohmann::json stage_timings_json(const std::vector<VoFrameResult>& frames);

/// summary.json of a VO run: inputs (with sizes and hashes), method and options, counts (frames, failed frames by
/// reason, keyframes, skipped records), timings, metrics (given, may be null), vinav version, wall time.
nlohmann::json vo_summary_json(const VoRunResult& run, const std::vector<RunInput>& inputs, const std::string& method,
                               const VoRunOptions& options, const nlohmann::json& metrics);

/// ATE (SE(3) alignment, 0.02 s association) and RPE with a 1 s fixed delta of the run's trajectory against its
/// groundtruth, as JSON {"ate": ..., "rpe_1s": ...}; null when there is no groundtruth or too few poses (the reason
/// goes to *note).
nlohmann::json vo_metrics_json(const VoRunResult& run, std::string* note = nullptr);

/// Writes vo.tum (T_w_c of the good frames, "# frame: camera") atomically.
void write_vo_trajectory(const std::filesystem::path& path, const VoRunResult& run, const std::string& comment);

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

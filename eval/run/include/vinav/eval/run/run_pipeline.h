// One `vinav run` as a library call: the VO over the data set and/or the fusion with the IMU, into a run folder.
//
// Writes into DIR: frames.csv, vo.tum (T_w_c of the good frames) and the fusion's files, each appended and
// flushed as it comes, so a run that stops keeps every pose it had; summary.json once, at the end — when the run
// fails, with an "error" entry before the exception goes on to the caller. Plots are the caller's
// (vinav/eval/report/: filter.png, trajectory.png), from what this returns.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vinav/eval/config/run_config.h"
#include "vinav/eval/run/fusion_run.h"
#include "vinav/eval/run/vo_run.h"

namespace vinav {

/// Told as the run goes; each may be empty.
struct RunObserver {
  VoFrameCallback frame;  ///< after each VO frame (progress)
  RunNote note;           ///< messages for a person (the CLI's stderr)
};

/// What a run produced (summary is what summary.json holds).
struct RunOutput {
  std::optional<VoRunResult> vo;            ///< when config.dataset was given
  std::optional<FusionRunSummary> fusion;   ///< when config.imu was given
  nlohmann::json vo_metrics;                ///< ATE/RPE of vo.tum against groundtruth.txt, or null
  nlohmann::json fused_metrics;             ///< ATE/RPE of fused_frames.tum (VO fusion) against it, or null
  std::string metrics_note;                 ///< why a metric is missing, when one is
  nlohmann::json summary;
};

/// Runs what config asks for into out_dir (created). Throws what the parts throw (InputError naming the file,
/// std::invalid_argument, std::runtime_error), after writing summary.json with the error.
RunOutput run_pipeline(const RunConfig& config, const std::filesystem::path& out_dir,
                       const RunObserver& observer = {});

}  // namespace vinav

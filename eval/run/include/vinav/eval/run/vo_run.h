// Running the visual odometry over a TUM RGB-D folder (as a RunConfig says) and its per-frame results.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vinav/eval/config/run_config.h"
#include "vinav/frontend/visual_odometry.h"
#include "vinav/sensors/tum_dataset.h"

namespace vinav {

/// What a VO run produced.
struct VoRunResult {
  std::vector<VoFrameResult> frames;            ///< one per processed frame, in order
  std::optional<TumTrajectory> groundtruth;     ///< the dataset's groundtruth.txt when present
  int dataset_frames = 0;                       ///< associated pairs in the folder
  int unpaired_rgb = 0, unpaired_depth = 0;
  int skipped_records = 0;                      ///< bad lines skipped by the readers (skip_bad)
  int dropped_frames = 0;                       ///< frames inside RunConfig::drop_frames, not given to the VO
  Timestamp first_frame_t = 0;                  ///< colour stamp of the data set's first frame (drop_frames origin)
  std::string extractor_name;
  double wall_s = 0.0;

  int failed() const;
  /// Reason text -> count, over failed frames.
  std::map<std::string, int> failure_reasons() const;
  /// T_w_c of the good frames, stamped with the colour stamps (what vo.tum holds).
  std::vector<StampedPose> trajectory() const;
  /// The absolute measurements (T_w_c) of every frame, failures included with their status (fusion input).
  std::vector<PoseMeasurement> absolute_measurements() const;
  /// The frame-to-frame motions T_prev_cur of the good frames after the first.
  std::vector<PoseMeasurement> relative_measurements() const;
};

/// Called after each frame: (result, index, total frames to process).
using VoFrameCallback = std::function<void(const VoFrameResult&, int, int)>;

/// Loads config.dataset (skip_bad reaches its readers), runs the odometry frame by frame (max_frames,
/// drop_frames, pipelined as configured) and returns every result. Throws InputError for a bad folder or (without
/// skip_bad) a bad image, naming the file; std::invalid_argument for an invalid config.
VoRunResult run_visual_odometry(const RunConfig& config, const VoFrameCallback& on_frame = {});

/// Runs the odometry on frames already loaded (tests, benchmarks): same as run_visual_odometry's inner loop.
VoRunResult run_visual_odometry_on(const std::vector<RgbdFrame>& frames, const RunConfig& config,
                                   const VoFrameCallback& on_frame = {});

}  // namespace vinav

// trajectory.png of a run: a top-down view of the ground truth, the VO and the fused estimate, outages marked.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/sensors/types.h"

namespace vinav {

/// What trajectory.png shows. Estimates are drawn after an SE(3) alignment to the truth (the one their ATE uses).
struct TrajectoryPlotData {
  std::vector<StampedPose> truth;   ///< T_w_c of the ground truth (the part the run covers is drawn)
  std::vector<StampedPose> vo;      ///< vo.tum
  std::vector<StampedPose> fused;   ///< fused_frames.tum; empty without fusion
  std::vector<std::pair<Timestamp, Timestamp>> outages;  ///< visual outages [t0, t1] (e.g. --drop-frames)
  std::string title;
};

/// Writes the x-y plot (metres, equal scale) of the truth, the VO and the fused estimate, the truth inside each
/// outage drawn thick in orange and each estimate's first pose after an outage circled. Writes nothing when there
/// is no truth or no estimate; an estimate too short to align is left out (named in the legend).
void plot_trajectory_topdown(const std::filesystem::path& png, const TrajectoryPlotData& data);

}  // namespace vinav

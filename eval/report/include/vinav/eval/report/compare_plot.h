// The PNGs of `vinav compare` for one run folder: trajectories from above, ATE error over time, and the filter
// against the batch (position and attitude difference over time, the pose NEES per epoch with its χ² band), and the
// estimators' pose NEES against the ground truth over time with its band.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/eval/report/compare.h"

namespace vinav {

/// Writes <prefix>_trajectories.png and <prefix>_error.png (when a trajectory was compared to the reference), and
/// <prefix>_filter_vs_batch.png (when the folder had a smoother to compare the filter with) and <prefix>_nees_truth.png
/// (when the NEES against the reference was computed) into dir; returns the file names written.
std::vector<std::string> write_compare_plots(const RunComparison& run, const std::filesystem::path& dir,
                                             const std::string& prefix);

}  // namespace vinav

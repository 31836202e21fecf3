// `vinav compare RUN_DIR...`: every trajectory of one or more run folders (VO, filter, RTS, window, batch) against
// a reference with the TUM protocol, one table per run folder and a study table (one row per run), as Markdown.
//
// The reference of a run folder: --gt when given (a TUM file, or a state CSV such as EuRoC's state_20hz.csv), else
// the groundtruth.txt its summary.json lists as an input (TUM RGB-D runs), else the folder's batch.tum (the filter
// and window against the batch solution; the table says so). ATE as evaluate_ate.py (association 0.02 s, the stated
// alignment), RPE as evaluate_rpe.py --fixed_delta with a delta in seconds. A folder with the filter and a batch
// (or window) solution also gets the filter-minus-smoother difference over time and the filter's NEES against the
// batch (compare_filter.h). Against a body-frame ground truth, every covariance table's pose NEES
// (compare_truth_nees.h). With a plot folder, PNGs of the trajectories (top-down), the error over time and the
// filter against the batch (compare_plot.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vinav/eval/metrics/metrics.h"
#include "vinav/eval/report/compare_biases.h"
#include "vinav/eval/report/compare_filter.h"
#include "vinav/eval/report/compare_truth_nees.h"

namespace vinav {

struct CompareOptions {
  std::vector<std::filesystem::path> runs;
  std::filesystem::path gt;            ///< empty: per folder (see the header text)
  /// Reference biases (compare_biases.h): a state CSV or a simulated world's imu_biases.csv; empty: --gt when it is a
  /// state CSV, else no bias table.
  std::filesystem::path gt_biases;
  AlignMode align = AlignMode::SE3;    ///< ATE alignment (TUM protocol: se3)
  double rpe_delta_s = 1.0;            ///< RPE over this many seconds
  double max_difference_s = 0.02;      ///< association window
  TruthGauge nees_gauge = TruthGauge::Auto;  ///< how the reference enters the estimators' world for their NEES
  /// The reference's clock: a run's camera-clock files (vo.tum, fused_frames.tum) and its IMU-clock ones (fused.tum,
  /// smoothed.tum, window*.tum, batch.tum, the covariance tables) differ by the run's td (t_imu = t_cam + td,
  /// summary.json fusion.td_s); each is compared with the reference moved onto its clock. Auto: the IMU clock for a
  /// state CSV (EuRoC state_20hz.csv), else the camera clock (a data set's or a simulated world's groundtruth).
  enum class Clock { Auto, Camera, Imu };
  Clock gt_clock = Clock::Auto;
  std::filesystem::path plot_dir;      ///< where the PNGs go (empty: none)
  std::string plot_prefix = "compare"; ///< <prefix>_<run number>_<what>.png
  bool IsValid(std::string* error) const;
};

/// The trajectory files a run folder may hold, in table order.
const std::vector<std::string>& run_trajectory_files();

struct TrajectoryComparison {
  std::string file;        ///< e.g. "batch.tum"
  std::string frame;       ///< its "# frame:" header
  int poses = 0, pairs = 0;
  std::int64_t first_ns = 0;  ///< its first stamp
  double ate_rmse = 0, ate_max = 0;  ///< metres
  double rpe_trans_rmse = 0, rpe_rot_rmse_deg = 0;
  int rpe_pairs = 0;
  std::string note;        ///< why a figure is missing (empty when all are there)
  std::vector<Eigen::Vector2d> aligned_xy;  ///< the estimate's x-y after the ATE's alignment (plots)
  std::vector<Eigen::Vector2d> error;       ///< (reference stamp − t0 in s, ATE error in m) per pair (plots)
};

struct RunComparison {
  std::filesystem::path run;
  std::string reference;   ///< what the trajectories were compared against
  double td_s = 0.0;       ///< the run's camera-IMU offset (summary.json), by which the reference was moved
  std::string clock_note;  ///< how the reference's clock was matched (empty when td is 0)
  std::vector<TrajectoryComparison> rows;
  std::int64_t t0_ns = 0;                      ///< the first stamp of any trajectory in the folder
  std::vector<Eigen::Vector2d> reference_xy;   ///< over the span the trajectories cover (plots)
  std::vector<FilterDifference> differences;   ///< fused.tum minus batch.tum / window_lag.tum
  FilterNees nees;                             ///< the filter against the batch
  TruthNees truth_nees;                        ///< every covariance table against the reference (compare_truth_nees.h)
  std::string bias_reference;                  ///< empty: no reference biases given
  std::vector<BiasComparison> biases;          ///< per estimate with biases (filter, batch)
  std::vector<std::string> plots;              ///< file names written into plot_dir
};

bool parse_reference_clock(const std::string& text, CompareOptions::Clock* clock);  ///< "auto" | "camera" | "imu"
/// Throws InputError for a folder that is missing or holds no trajectory, or an unreadable reference.
std::vector<RunComparison> compare_runs(const CompareOptions& options);
/// The Markdown report: one table per run, then (with several runs) the study table of ATE RMSE per trajectory.
std::string compare_markdown(const std::vector<RunComparison>& runs, const CompareOptions& options);

}  // namespace vinav

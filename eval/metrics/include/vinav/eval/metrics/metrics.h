// Trajectory metrics exactly as TUM's evaluate_ate.py / evaluate_rpe.py: association, alignment, ATE, RPE.
//
// ATE: the estimate is associated with the groundtruth (associate.py, `associate_stamps`), its positions are
// aligned onto the groundtruth's (Horn/Umeyama: SE(3) as the script, or Sim(3), position + yaw, none), and the
// per-pair error is |s·R·p_est + t − p_gt|.
// RPE: `evaluate_rpe.py --fixed_delta`: pairs (i, j) on the estimate with j the index nearest to index_i + delta
// (frames or seconds), dropped when j is the last pose; the groundtruth pose nearest to each stamp, dropped beyond
// 2 × median groundtruth spacing; Err = (E_j⁻¹E_i)⁻¹ · (G_j⁻¹G_i) = E_i⁻¹ E_j G_j⁻¹ G_i.
// ../shared/data/trajectory_reference/README.md states what the scripts do; tests reproduce its figures.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "vinav/sensors/rigid_fit.h"
#include "vinav/sensors/tum_trajectory.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// How the estimate is aligned to the groundtruth before ATE.
enum class AlignMode {
  SE3,     ///< rotation + translation (evaluate_ate.py)
  Sim3,    ///< rotation + translation + scale (Umeyama; monocular-style estimates)
  PosYaw,  ///< translation + rotation about z only (4-DoF; both frames gravity aligned, z up or down)
  None,    ///< compared as given
};
const char* to_string(AlignMode mode);  ///< "se3", "sim3", "posyaw", "none"
std::optional<AlignMode> parse_align_mode(std::string_view text);

/// x_gt ≈ scale · R · x_est + t.
using Alignment = SimilarityTransform;

/// The alignment that maps the columns of `model` (estimate) onto `data` (groundtruth) in least squares, for the
/// given mode. SE3 is evaluate_ate.py's align(): SVD of Σ data_c·model_cᵀ, reflection fixed by det. Throws
/// std::invalid_argument when there are too few points (SE3/Sim3: 3, PosYaw: 2, None: 0), the points are not
/// finite, or (Sim3) the model points all coincide.
Alignment align_points(const Eigen::Matrix3Xd& model, const Eigen::Matrix3Xd& data, AlignMode mode);

/// The alignment applied to whole poses: p' = s·R·p + t, q' = R·q (e.g. to plot an aligned estimate).
std::vector<StampedPose> apply_alignment(const Alignment& alignment, const std::vector<StampedPose>& poses);

/// Statistics as the scripts print them (numpy: median of an even count = mean of the two middle values,
/// std with ddof = 0).
struct ErrorStats {
  int count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};
/// Throws std::invalid_argument on an empty or non-finite input.
ErrorStats compute_stats(std::vector<double> values);

struct AteOptions {
  AlignMode align = AlignMode::SE3;  ///< --align
  double max_difference_s = 0.02;    ///< association window (associate.py --max_difference)
  double offset_s = 0.0;             ///< added to the estimate stamps (--offset)
  double scale = 1.0;                ///< estimate positions are multiplied by this before alignment (--scale)
  bool IsValid(std::string* error) const;
};

struct AteResult {
  AteOptions options;
  int gt_poses = 0, est_poses = 0;
  ErrorStats trans;                          ///< translational error after alignment, metres; trans.count = pairs
  Alignment alignment;                       ///< est -> gt
  std::vector<std::pair<int, int>> matches;  ///< (gt index, est index), sorted by gt stamp
  std::vector<double> errors;                ///< per match, metres
  int pairs() const { return trans.count; }
};

/// Throws std::invalid_argument when too few pairs associate for the alignment (message says how many).
AteResult compute_ate(const TumTrajectory& gt, const TumTrajectory& est, const AteOptions& options);
AteResult compute_ate(const TumTrajectory& gt, const TumTrajectory& est, AlignMode align = AlignMode::SE3,
                      double max_difference_s = 0.02);
/// In-memory trajectories (stamps_s derived by tum_stamp_seconds, as if written and read back).
AteResult compute_ate(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est,
                      AlignMode align = AlignMode::SE3, double max_difference_s = 0.02);

enum class DeltaUnit { Frames, Seconds };
const char* to_string(DeltaUnit unit);  ///< "f", "s"
std::optional<DeltaUnit> parse_delta_unit(std::string_view text);  ///< "f"/"frames", "s"/"seconds"

struct RpeOptions {
  double delta = 1.0;                 ///< --delta (frames or seconds)
  DeltaUnit unit = DeltaUnit::Frames; ///< --delta_unit
  double offset_s = 0.0;              ///< added to the estimate stamps
  double scale = 1.0;                 ///< estimate relative translations are multiplied by this
  bool IsValid(std::string* error) const;
};

struct RpeResult {
  RpeOptions options;
  int gt_poses = 0, est_poses = 0;
  int candidate_pairs = 0;           ///< estimate pairs before the groundtruth check
  double gt_max_difference_s = 0.0;  ///< 2 × median groundtruth spacing: the limit of the groundtruth lookup
  ErrorStats trans;                  ///< metres; trans.count = kept pairs
  ErrorStats rot_deg;                ///< degrees, every figure (the median truly in degrees)
  /// evaluate_rpe.py prints the rotational median without converting it: this value, in radians.
  double rot_median_as_printed_by_script = 0.0;
  std::vector<std::pair<int, int>> pairs_est;  ///< kept (i, j) estimate indices
  std::vector<double> trans_errors, rot_errors_rad;
  int pairs() const { return trans.count; }
};

/// Throws std::invalid_argument when the stamps do not overlap (fewer than 2, as the script) or no pair remains.
/// The script subsamples randomly to 10000 pairs when there are more; vinav always uses every pair.
RpeResult compute_rpe(const TumTrajectory& gt, const TumTrajectory& est, const RpeOptions& options);
RpeResult compute_rpe(const TumTrajectory& gt, const TumTrajectory& est, double delta = 1.0,
                      DeltaUnit unit = DeltaUnit::Frames);
RpeResult compute_rpe(const std::vector<StampedPose>& gt, const std::vector<StampedPose>& est, double delta = 1.0,
                      DeltaUnit unit = DeltaUnit::Frames);

/// The scripts' find_closest_index: bisection returning the nearest element (first met on a tie; at once on an
/// exact hit). L sorted ascending, non-empty.
int find_closest_index(const std::vector<double>& sorted, double t);

nlohmann::json to_json(const ErrorStats& stats);
nlohmann::json to_json(const AteResult& result);  ///< options, pairs, stats, alignment (no per-pair errors)
nlohmann::json to_json(const RpeResult& result);
/// Plain-text tables, one row per statistic, figures printed with 6 decimals as the scripts do.
std::string format_table(const AteResult& result);
std::string format_table(const RpeResult& result);

}  // namespace vinav

// The NEES of a run folder's estimators against the ground truth (`vinav compare --gt`): at every row of
// filter_covariance.csv, batch_covariance.csv and batch_filter_data_covariance.csv (state + 15×15 covariance), the pose
// error e = x_ref ⊟ x_est in the vinav error state ([δp, φ], R = R_ref·Exp(φ)) against the estimator's own P, for the
// pose (6-D), position and attitude (3-D each), with χ² 95 % bands.
//
// The reference is put into the estimators' world by the gauge only, never by a fit that would absorb estimated
// errors: for visual odometry the world is the run's start (position and heading fixed by the prior all estimators of
// the run share, tilt estimated from gravity), so the reference is moved by the yaw and position that make it agree
// with the run's start — the first pose of fused.tum, else the first row of the filter's table — (4-DOF; the tilt
// difference stays an error) and the rows at that epoch, zero by construction in those directions, are left out; pose
// fixes are already in the world (EuRoC): no alignment. The reference must be the body B the rows are (a state CSV or
// a TUM file whose "# frame:" header names the body/IMU); anything else is refused with a note.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vinav/eval/report/compare_filter.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// How the reference enters the estimator's world: Auto = Start for a visual-odometry run (summary.json
/// fusion.measurements), None otherwise; Start = 4-DOF at the first row; None = as it is.
enum class TruthGauge { Auto, Start, None };
std::optional<TruthGauge> parse_truth_gauge(const std::string& s);  ///< "auto" | "start" | "none"
std::string to_string(TruthGauge g);

/// The reference of the NEES: its poses, where it came from, and its "# frame:" header (empty for a state CSV).
struct TruthReference {
  std::string name;
  std::string frame;
  bool state_csv = false;  ///< a state CSV (EuRoC state_20hz.csv): the body B by its format
  std::vector<StampedPose> poses;
};
/// Empty when the reference is the body B the estimators' rows are, else why the NEES is refused.
std::string body_frame_refusal(const TruthReference& ref);

struct EstimatorTruthNees {
  std::string table;       ///< e.g. "filter_covariance.csv"
  std::string estimator;   ///< e.g. "filter (posterior after each epoch)"
  int rows = 0;            ///< rows in the table
  int outside = 0;         ///< rows with no reference pose at their stamp (outside its span or across a gap)
  int gauge_rows = 0;      ///< rows left out at the gauge's epoch (with Start: the first; the batch's start keyframe)
  std::vector<NeesBlock> blocks;              ///< pose 6-D, position 3-D, attitude 3-D
  std::vector<Eigen::Vector2d> pose_series;   ///< (t − t0 in s, pose NEES) per row used
};

struct TruthNees {
  bool available = false;
  std::string note;    ///< why not computed, when not available
  TruthGauge gauge = TruthGauge::None;  ///< the one applied (Auto resolved)
  std::string gauge_text;               ///< the alignment used, in words
  std::string gauge_table;              ///< Start: the file whose first pose fixed it (fused.tum if there)
  Eigen::Vector4d gauge_yaw_shift = Eigen::Vector4d::Zero();  ///< Start: (yaw rad, x, y, z) applied to the reference
  std::vector<EstimatorTruthNees> estimators;
};

/// The NEES of every covariance table in `run` against ref. summary: the folder's summary.json (null when none),
/// for Auto. Throws InputError (file and line) for a malformed table; a missing one is skipped, none at all or a
/// reference that is not the body B gives available = false with a note.
TruthNees nees_against_truth(const std::filesystem::path& run, const TruthReference& ref, TruthGauge gauge,
                             const nlohmann::json& summary, Timestamp t0);

}  // namespace vinav

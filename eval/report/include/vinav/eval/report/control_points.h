// Control points the paper's way (Gao et al. 2019, Tables 3-10): the estimated position at the moment the true
// robot passes each waypoint, and the mean absolute coordinate error over the waypoints; the paper's tables as data.
//
// A pass is found in order along the true trajectory: for waypoint i, the first stretch after the previous pass
// where the true planar position comes within pass_radius_m of the waypoint, and in it the closest approach (refined
// between samples by projecting the waypoint on the segment). The estimate is then interpolated at that instant
// (linearly in position between its own stamps, so a 1 Hz visual odometry is judged between its frames).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "vinav/sensors/types.h"

namespace vinav {

struct ControlPointOptions {
  double pass_radius_m = 0.30;  ///< the true robot "passes" a waypoint when it comes this close (closest approach)
};

/// When the true trajectory passes one waypoint.
struct ControlPointPass {
  int waypoint = 0;              ///< 1-based, as the paper numbers them
  Eigen::Vector2d truth = Eigen::Vector2d::Zero();  ///< the waypoint
  Timestamp t = 0;               ///< closest approach of the true trajectory
  double miss_m = 0.0;           ///< planar distance of the true trajectory from the waypoint at t
  bool within_radius = true;     ///< false: never within pass_radius_m after the previous pass (closest taken)
};

/// Passes of the waypoints in order along truth (sorted by t, at least 2 poses). Throws std::invalid_argument
/// for an empty trajectory or no waypoints.
std::vector<ControlPointPass> find_control_point_passes(const std::vector<StampedPose>& truth,
                                                        const std::vector<Eigen::Vector2d>& waypoints,
                                                        const ControlPointOptions& options = {});

/// One row of a control-point table.
struct ControlPointRow {
  ControlPointPass pass;
  bool has_estimate = false;     ///< false when the pass lies outside the estimate's span
  Eigen::Vector2d estimate = Eigen::Vector2d::Zero();
  Eigen::Vector2d abs_error = Eigen::Vector2d::Zero();  ///< |estimate − truth| per coordinate
};

/// A control-point table and its averages (the paper's Tables 4, 6, 8, 10: mean absolute x and y error over the
/// rows, the start point included).
struct ControlPointTable {
  std::vector<ControlPointRow> rows;
  Eigen::Vector2d mean_abs_error = Eigen::Vector2d::Zero();  ///< over the rows with an estimate
  double mean_distance_m = 0.0;  ///< mean planar distance estimate–truth over those rows
  int missing = 0;               ///< rows without an estimate
};

/// The estimate (sorted by t) at each pass. A pass up to hold_ns after the estimate's last stamp takes its last
/// position (a 1 Hz camera's last frame may precede the end of the true run by up to one period).
ControlPointTable evaluate_control_points(const std::vector<ControlPointPass>& passes,
                                          const std::vector<StampedPose>& estimate, Timestamp hold_ns = 0);

/// Linear interpolation of the planar position of a sorted trajectory at t; false outside its span.
bool planar_position_at(const std::vector<StampedPose>& poses, Timestamp t, Eigen::Vector2d* xy);

/// One of the paper's waypoint tables (paper_tables/{line,ellipse,polygon}_control_points.csv): true waypoints and
/// the Kinect-only and IMU/Kinect estimates, metres.
struct PaperControlPointTable {
  std::string name;              ///< "line", "ellipse", "polygon"
  std::vector<Eigen::Vector2d> truth, kinect, imu_kinect;
  /// Mean absolute error of a column over all rows (the start point included), as the paper_tables README
  /// recomputes it.
  static Eigen::Vector2d mean_abs_error(const std::vector<Eigen::Vector2d>& est,
                                        const std::vector<Eigen::Vector2d>& truth);
};

/// The paper's stated averages (Tables 6, 8, 10; x then y), which paper_tables/README.md checks against the tables.
struct PaperStatedAverages {
  Eigen::Vector2d kinect, imu_kinect;
};
PaperStatedAverages paper_stated_averages(const std::string& scenario);

/// Reads <tables_dir>/<scenario>_control_points.csv. Throws InputError naming file and line.
PaperControlPointTable load_paper_control_points(const std::filesystem::path& tables_dir, const std::string& scenario);

}  // namespace vinav

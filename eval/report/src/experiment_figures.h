// Internal to the experiment report: its figures (Figures 10-12 style, error and λ over time), its CSV tables and
// the reading of the results against the paper.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/eval/report/experiment_jobs.h"

namespace vinav::report {

/// Per path: <scenario>_trajectory.png (truth with numbered control points, Kinect, IMU/Kinect EKF and AFEKF),
/// <scenario>_error.png (planar error over time of every estimator), <scenario>_lambda.png (the AFEKF's λ); and
/// fr1_xyz_trajectory.png. Of the lowest seed, default front end. Returns the file names written.
std::vector<std::string> write_experiment_figures(const MergedOutcomes& merged, const std::filesystem::path& dir);

/// tables/control_points.csv (every seed, front end, estimator and waypoint) and tables/runs.csv (one row per seed,
/// front end and estimator: mean abs x/y, ATE, RPE, NIS, λ, failed frames).
void write_experiment_csv_tables(const MergedOutcomes& merged, const std::filesystem::path& dir);

/// "## Reading": where the results agree with the paper and where not, with the figures that say so.
std::string experiment_reading(const MergedOutcomes& merged, const std::filesystem::path& tables_dir);

}  // namespace vinav::report

namespace vinav {
using report::experiment_reading;
using report::write_experiment_csv_tables;
using report::write_experiment_figures;
}  // namespace vinav

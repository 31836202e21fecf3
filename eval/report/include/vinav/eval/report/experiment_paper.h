// The jobs of `vinav experiment paper`: the simulated paper paths (Tables 5-10), the feature study on real fr1_xyz
// pairs (Tables 1-2), the 2-D SLAM study (Tables 3-4) and the fusion on real fr1_xyz frames with a semi-real IMU.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vinav/eval/report/experiment_jobs.h"

namespace vinav {

/// The control points of a paper path as its table lists them (Table 5: 6 rows, Table 7: 7 — the return to the
/// start is not a row —, Table 9: 9, start and end at (0, 0)).
std::vector<Eigen::Vector2d> paper_control_waypoints(const std::string& scenario);

/// A simulated paper path: renders the world (1 Hz camera, 100 Hz Xsens-class IMU, seed), runs every front end of the
/// settings and every estimator (experiment_runs.h) on it.
nlohmann::json run_sim_job(const ExperimentJob& job, const JobContext& ctx);
/// Tables 1-2: classic SIFT, the paper's improved SIFT and vinav's default on real fr1_xyz pairs k -> k+5.
nlohmann::json run_features_job(const ExperimentJob& job, const JobContext& ctx);
/// Tables 3-4: the 2-D EKF-SLAM or AFEKF-SLAM Monte-Carlo study (job.scenario = ekf | afekf).
nlohmann::json run_slam_job(const ExperimentJob& job, const JobContext& ctx);
/// VO on the real fr1_xyz frames fused with a semi-real IMU (spline through the mocap + Xsens noise).
nlohmann::json run_fr1_job(const ExperimentJob& job, const JobContext& ctx);

/// Dispatches on job.kind; the JobRunner of `vinav experiment paper`.
nlohmann::json run_paper_experiment_job(const ExperimentJob& job, const JobContext& ctx);

}  // namespace vinav

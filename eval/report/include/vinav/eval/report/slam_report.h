// 2-D SLAM study I/O: loads the simulator's map and parameters and the paper's Tables 3/4, prints the
// Monte-Carlo report beside the paper's figures, writes CSV/JSON and PNG plots of one run and of NEES over time.
#pragma once

#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "vinav/estimation/slam2d/montecarlo.h"

namespace vinav {

/// One row of the paper's Table 3 (slam_control_points.csv): a control point and both filters' estimates.
struct PaperControlPoint {
  int point = 0;                           ///< 1-based as in the paper
  slam2d::Point2 truth, ekf, afekf;        ///< [m]
};

/// What ../shared/data/bailey_slam and ../shared/data/paper_tables hold for the study.
struct SlamStudyData {
  slam2d::World world;
  slam2d::SimOptions sim;                  ///< from params.yaml (loops, noise switches included)
  slam2d::FilterOptions filter;            ///< gates, known association and the inflation switch from params.yaml
  std::vector<PaperControlPoint> paper;    ///< Table 3
  std::filesystem::path bailey_dir, tables_dir;
};

/// Reads landmarks.csv, waypoints.csv and params.yaml from bailey_dir and slam_control_points.csv from
/// tables_dir. Throws InputError naming file and line on anything malformed or unsupported (e.g. the IEKF or
/// heading-observation switches, which this port does not implement).
SlamStudyData load_slam_study_data(const std::filesystem::path& bailey_dir, const std::filesystem::path& tables_dir);

/// What the report says about the run configuration.
struct SlamReportInfo {
  std::string filter_name;   ///< "ekf" | "afekf"
  std::string fade_blocks;   ///< "whole" | "vehicle" (afekf only)
  std::uint64_t seed = 1;
  int threads = 1;
};

/// The text report: Table 3/4 beside the paper, RMSE and NEES over time, landmark RMSE, association, run time.
void print_slam_report(std::ostream& out, const SlamStudyData& data, const slam2d::MonteCarloOptions& mc,
                       const slam2d::MonteCarloResult& result, const SlamReportInfo& info);

/// Writes into dir (created): summary.json, timeseries.csv, control_points.csv, runs.csv, trace.csv, landmarks.csv,
/// map.png (the traced run: truth, estimate, landmarks, 2σ ellipses), nees.png and rmse.png. Atomic per file.
void write_slam_outputs(const std::filesystem::path& dir, const SlamStudyData& data,
                        const slam2d::MonteCarloOptions& mc, const slam2d::MonteCarloResult& result,
                        const SlamReportInfo& info);

/// The plots alone (used by write_slam_outputs).
void plot_slam_map(const std::filesystem::path& png, const SlamStudyData& data, const slam2d::MonteCarloResult& result,
                   const std::string& title);
void plot_slam_nees(const std::filesystem::path& png, const slam2d::MonteCarloResult& result, const std::string& title);
void plot_slam_rmse(const std::filesystem::path& png, const slam2d::MonteCarloResult& result, const std::string& title);

}  // namespace vinav

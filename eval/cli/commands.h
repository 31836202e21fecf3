// The `vinav` subcommands: each adds itself to the CLI11 app; eval/main.cpp calls them in order.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace vinav::cli {

void add_eval_command(CLI::App& app);            ///< vinav eval: ATE/RPE of an estimate against groundtruth
void add_match_command(CLI::App& app);           ///< vinav match: features + matching on two frames
void add_run_command(CLI::App& app);             ///< vinav run: VO, fusion, fixes-only fusion into a run folder
void add_compare_command(CLI::App& app);         ///< vinav compare: trajectories of run folders against a reference
void add_live_command(CLI::App& app);            ///< vinav live: Kinect + IMU live run, recording
void add_simulate_world_command(CLI::App& simulate);  ///< vinav simulate world
void add_simulate_imu_command(CLI::App& simulate);    ///< vinav simulate imu
void add_simulate_slam_command(CLI::App& simulate);   ///< vinav simulate slam
/// vinav experiment paper | merge; command_line is quoted in the report.
void add_experiment_command(CLI::App& app, const std::string& command_line);

}  // namespace vinav::cli

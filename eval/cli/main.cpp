// vinav: the command-line tool. Each subcommand lives in eval/cli/cli_<command>.cpp.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include <tbb/global_control.h>

#include "commands.h"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"vinav " VINAV_VERSION " - RGB-D + IMU indoor localisation (improved SIFT VO + AFEKF)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vinav " VINAV_VERSION);
  vinav::cli::add_eval_command(app);
  vinav::cli::add_match_command(app);
  vinav::cli::add_run_command(app);
  vinav::cli::add_compare_command(app);
  vinav::cli::add_live_command(app);
  CLI::App* simulate = app.add_subcommand("simulate", "Simulated worlds: RGB-D + IMU datasets, IMU logs, 2-D SLAM");
  simulate->require_subcommand(1);
  vinav::cli::add_simulate_world_command(*simulate);
  vinav::cli::add_simulate_imu_command(*simulate);
  vinav::cli::add_simulate_slam_command(*simulate);
  std::string command_line = "vinav";
  for (int i = 1; i < argc; ++i) command_line += std::string(" ") + argv[i];
  vinav::cli::add_experiment_command(app, command_line);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    // Subcommand callbacks run inside parse(); a bad input surfaces here with its file:line message.
    std::cerr << "vinav: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // oneTBB's worker threads joined before exit: a clean shutdown, and LeakSanitizer's exit-time check (which stops
  // every thread) crashed on workers still winding down.
  tbb::task_scheduler_handle workers(tbb::attach{});
  const int status = run(argc, argv);
  tbb::finalize(workers, std::nothrow);
  return status;
}

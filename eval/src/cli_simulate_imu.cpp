// TEMPORARY registration of 'vinav simulate_imu' until its owner replaces this file.
#include <stdexcept>
#include "vinav/eval/commands.h"
namespace vinav::cli {
void add_simulate_imu_command(CLI::App& app) {
  app.add_subcommand("imu", "(not built yet)")->callback([] { throw std::runtime_error("not built yet"); });
}
}  // namespace vinav::cli

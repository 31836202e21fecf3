// TEMPORARY registration of 'vinav run' until its owner replaces this file.
#include <stdexcept>
#include "vinav/eval/commands.h"
namespace vinav::cli {
void add_run_command(CLI::App& app) {
  app.add_subcommand("run", "(not built yet)")->callback([] { throw std::runtime_error("not built yet"); });
}
}  // namespace vinav::cli

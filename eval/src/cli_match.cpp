// TEMPORARY registration of 'vinav match' until its owner replaces this file.
#include <stdexcept>
#include "vinav/eval/commands.h"
namespace vinav::cli {
void add_match_command(CLI::App& app) {
  app.add_subcommand("match", "(not built yet)")->callback([] { throw std::runtime_error("not built yet"); });
}
}  // namespace vinav::cli

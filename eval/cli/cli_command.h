// Internal helper of the `vinav` subcommands (cli_*.cpp): a subcommand whose flags fill one shared options struct.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

namespace vinav::cli {

/// A subcommand and the options struct its flags fill.
template <typename Options>
struct Command {
  CLI::App* app;
  std::shared_ptr<Options> options;
};

/// Adds the subcommand `name` to parent with a default Options for its flags to fill; once parsed, it calls
/// run(options). What run throws reaches the one handler in main.cpp (message and exit code).
template <typename Options, typename Run>
Command<Options> add_command(CLI::App& parent, const std::string& name, Run run, const std::string& description) {
  auto options = std::make_shared<Options>();
  CLI::App* app = parent.add_subcommand(name, description);
  app->callback([options, run] { run(*options); });
  return {app, options};
}

}  // namespace vinav::cli

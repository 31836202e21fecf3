// Runs the built `vinav` binary from a test and captures its exit status, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace vinav::test {

struct CliRun {
  int status = -1;
  std::string out, err;
};

/// A per-process temporary path, "vinav_<prefix>_<pid>_<name>" in the system's temp folder.
inline std::filesystem::path temp_path(const std::string& prefix, const std::string& name) {
  return std::filesystem::temp_directory_path() / ("vinav_" + prefix + "_" + std::to_string(::getpid()) + "_" + name);
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Runs `vinav <args>` (VINAV_BINARY) through the shell; prefix keeps the captured-output files of suites apart.
inline CliRun run_vinav(const std::string& args, const std::string& prefix) {
  const auto out = temp_path(prefix, "stdout"), err = temp_path(prefix, "stderr");
  const std::string cmd = std::string(VINAV_BINARY) + " " + args + " >" + out.string() + " 2>" + err.string();
  CliRun r;
  const int s = std::system(cmd.c_str());
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace vinav::test

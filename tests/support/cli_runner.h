// Runs the built `vinav` binary from a test and captures its exit status, stdout and stderr.
#pragma once

#include <gtest/gtest.h>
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

/// The running test suite's name (also inside SetUpTestSuite): keeps the temporary files of suites apart.
inline std::string suite_prefix() {
  const ::testing::UnitTest* u = ::testing::UnitTest::GetInstance();
  if (const auto* info = u->current_test_info()) return info->test_suite_name();
  if (const auto* suite = u->current_test_suite()) return suite->name();
  return "tests";
}
inline std::filesystem::path temp_path(const std::string& name) { return temp_path(suite_prefix(), name); }
/// Runs `vinav ARGS` with this suite's temporary files.
inline CliRun vinav(const std::string& args) { return run_vinav(args, suite_prefix()); }

}  // namespace vinav::test

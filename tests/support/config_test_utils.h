// Helpers of the config test suites: expect an InputError, write a temporary YAML file, find a shipped config file.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_utils.h"
#include "vinav/sensors/errors.h"

namespace vinav::test {

/// Runs f, expects an InputError, returns it (a default one when nothing was thrown).
template <typename F>
InputError catch_input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError";
  return InputError("", 0, "");
}

/// Writes text to a fresh file under <gtest temp>/<suite_folder>/<test name>/ and returns its path.
inline std::filesystem::path write_temp_file(const std::string& suite_folder, const std::string& name,
                                             const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / suite_folder / info->name();
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

/// write_temp_file into a folder named after the running test's suite (one per test, so files never collide).
inline std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return write_temp_file("vinav_" + std::string(info->test_suite_name()), name, text);
}

/// A file of the repository's config/ folder (config/cameras/tum_fr1.yaml, ...).
inline std::filesystem::path repo_config(const std::string& relative) {
  return (data_path("..") / ".." / "config" / relative).lexically_normal();
}

}  // namespace vinav::test

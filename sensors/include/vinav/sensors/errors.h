// Typed errors for bad input: the message names the file, line (and column or key) and what was expected.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace vinav {

/// Bad or missing input data (a file, a line of it, an image, a config key). Never aborts the program.
class InputError : public std::runtime_error {
 public:
  /// line = 0 when the error concerns the whole file.
  InputError(std::filesystem::path file, int line, const std::string& what);
  const std::filesystem::path& file() const { return file_; }
  int line() const { return line_; }
  /// The bare description, without "file:line: ".
  const std::string& detail() const { return detail_; }

 private:
  std::filesystem::path file_;
  int line_;
  std::string detail_;
};

/// How a reader treats a malformed record: fail with InputError, or skip it and count it.
struct BadRecordPolicy {
  bool skip_bad = false;  ///< --skip-bad: skip and count instead of throwing
};

/// What a reader skipped (only non-zero with skip_bad), for summary.json.
struct SkipReport {
  int skipped = 0;
  std::string first_reason;  ///< "file:line: what", the first one skipped
  void add(const std::string& reason) {
    if (skipped++ == 0) first_reason = reason;
  }
};

}  // namespace vinav

// Test helper for the reader tests: a malformed line fails as an InputError naming "file:line: ", or is skipped once.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <string>

#include "vinav/sensors/errors.h"

namespace vinav::test {

/// One malformed line and a piece of the message it must give.
struct BadCase {
  std::string line, expect;
};

/// Expects read() to throw an InputError for `line` of file whose message begins "file:line: " and contains
/// c.expect.
template <typename Read>
void expect_bad_line(Read&& read, const std::filesystem::path& file, int line, const BadCase& c) {
  try {
    read();
    ADD_FAILURE() << "no error for: " << c.line;
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), line) << c.line;
    EXPECT_EQ(e.file(), file) << c.line;
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(file.string() + ":" + std::to_string(line) + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(c.expect), std::string::npos) << what;
  }
}

/// Expects, of a file read with skip_bad, `kept` records read and exactly one skipped whose reason begins with
/// prefix.
inline void expect_skipped_once(size_t records, size_t kept, const SkipReport& s, const std::string& prefix,
                                const BadCase& c) {
  EXPECT_EQ(records, kept) << c.line;
  EXPECT_EQ(s.skipped, 1) << c.line;
  EXPECT_EQ(s.first_reason.rfind(prefix, 0), 0u) << s.first_reason;
}

}  // namespace vinav::test

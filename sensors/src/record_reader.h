// Internal helper of the TUM text readers: the record loop (comments, blank lines, fields) and bad-record policy.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "text_parse.h"
#include "vinav/sensors/errors.h"
#include "vinav/sensors/types.h"

namespace vinav::detail {

/// A malformed record at path:line_no: InputError(path, line_no, what), or with policy.skip_bad counted into
/// *skipped as "path:line_no: what".
inline void bad_record(const std::filesystem::path& path, int line_no, const BadRecordPolicy& policy,
                       SkipReport* skipped, const std::string& what) {
  if (!policy.skip_bad) throw InputError(path, line_no, what);
  skipped->add(path.string() + ":" + std::to_string(line_no) + ": " + what);
}

/// Reads path and calls on_record(line_no, fields, bad) for every line that is neither blank nor a '#' comment,
/// its fields split by split_blank(commas); bad(what) is bad_record at that line. Each comment line (trimmed,
/// with its '#') goes to on_comment.
template <typename OnRecord, typename OnComment>
void for_each_record(const std::filesystem::path& path, bool commas, const BadRecordPolicy& policy,
                     SkipReport* skipped, OnRecord&& on_record, OnComment&& on_comment) {
  const std::string text = read_text_file(path);
  std::vector<Field> fields;
  for_each_line(text, [&](int line_no, std::string_view raw) {
    const std::string_view line = trim(raw);
    if (line.empty()) return;
    if (line.front() == '#') {
      on_comment(line);
      return;
    }
    const auto bad = [&](const std::string& what) { bad_record(path, line_no, policy, skipped, what); };
    split_blank(line, commas, &fields);
    on_record(line_no, fields, bad);
  });
}

template <typename OnRecord>
void for_each_record(const std::filesystem::path& path, bool commas, const BadRecordPolicy& policy,
                     SkipReport* skipped, OnRecord&& on_record) {
  for_each_record(path, commas, policy, skipped, on_record, [](std::string_view) {});
}

/// "expected <n> fields '<names>', got <k>" unless there are n fields; "" when there are.
inline std::string field_count_error(const std::vector<Field>& fields, size_t n, const char* names) {
  if (fields.size() == n) return "";
  return "expected " + std::to_string(n) + " fields '" + names + "', got " + std::to_string(fields.size());
}

/// "column <column>: timestamp '<text>' is not a decimal number of seconds".
inline std::string bad_stamp_error(int column, std::string_view text) {
  return "column " + std::to_string(column) + ": timestamp " + quoted(text) + " is not a decimal number of seconds";
}

/// Strictly increasing record stamps: remembers the last accepted stamp and its line.
class StampOrder {
 public:
  /// "" when t is later than the last accepted stamp (or none was), else "column <column>: timestamp <text>
  /// duplicates|is earlier than the stamp of line <n>".
  std::string check(Timestamp t, std::string_view text, int column) const {
    if (!have_ || t > last_) return "";
    return "column " + std::to_string(column) + ": timestamp " + std::string(text) +
           (t == last_ ? " duplicates" : " is earlier than") + " the stamp of line " + std::to_string(line_);
  }
  void accept(Timestamp t, int line_no) {
    have_ = true;
    last_ = t;
    line_ = line_no;
  }

 private:
  bool have_ = false;
  Timestamp last_ = 0;
  int line_ = 0;
};

}  // namespace vinav::detail

// One line of an IMU CSV log at a time (files, serial ports, stdin): the parser behind read_imu_csv.
#pragma once

#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/types.h"

namespace vinav {

namespace detail {
struct Field;
}

/// Parses `timestamp[ns],wx,wy,wz,ax,ay,az` (EuRoC) or `t[s],wx,wy,wz,ax,ay,az` line by line. The stamp format is
/// fixed by a `#` header naming "[ns]" or "[s]" before the first record, else detected from the first record (an
/// integer of >= 13 digits: ns). Stamps must be strictly increasing.
class ImuCsvLineParser {
 public:
  /// source names the stream in error messages (a file, "/dev/ttyUSB0", "stdin").
  explicit ImuCsvLineParser(std::filesystem::path source, BadRecordPolicy policy = {});
  ~ImuCsvLineParser();
  ImuCsvLineParser(ImuCsvLineParser&&) noexcept;
  ImuCsvLineParser& operator=(ImuCsvLineParser&&) noexcept;

  /// The sample on this line; nullopt for a blank, comment or column-name line, or a bad record skipped under
  /// policy.skip_bad. A trailing '\r' is ignored. Throws InputError(source, line_no, "column C: ...") otherwise.
  std::optional<ImuSample> parse(std::string_view line, int line_no);

  bool stamps_in_ns() const { return stamps_in_ns_; }
  const SkipReport& skipped() const { return skipped_; }

 private:
  std::filesystem::path source_;
  BadRecordPolicy policy_;
  SkipReport skipped_;
  bool stamps_in_ns_ = true;
  bool format_known_ = false;
  bool seen_data_or_header_ = false;
  bool have_last_ = false;
  Timestamp last_t_ = 0;
  int last_line_ = 0;
  std::vector<detail::Field> fields_;  // reused between lines: no allocation per sample
};

}  // namespace vinav

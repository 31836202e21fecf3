// IMU CSV reader/writer: EuRoC ns stamps (CRLF tolerated) or plain seconds, detected from the first record.
#include "vinav/sensors/imu_csv.h"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "text_parse.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/time.h"

namespace vinav {

namespace {

/// An integer stamp of nanoseconds: digits only (optional leading '-'), at most 19 of them.
std::optional<Timestamp> parse_ns(std::string_view s) {
  bool neg = false;
  if (!s.empty() && s.front() == '-') {
    neg = true;
    s.remove_prefix(1);
  }
  if (s.empty() || s.size() > 18 + 1) return std::nullopt;
  Timestamp v = 0;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
    if (v > (INT64_MAX - (c - '0')) / 10) return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return neg ? -v : v;
}

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

bool looks_like_header(std::string_view first_field) {
  for (char c : first_field)
    if (std::isalpha(static_cast<unsigned char>(c)) && c != 'e' && c != 'E') return true;
  return false;
}

}  // namespace

ImuLog read_imu_csv(const std::filesystem::path& path, const BadRecordPolicy& policy) {
  const std::string text = detail::read_text_file(path);
  ImuLog log;
  std::vector<detail::Field> fields;
  bool format_known = false;
  bool seen_data_or_header = false;
  int prev_line = 0;
  detail::for_each_line(text, [&](int line_no, std::string_view raw) {
    const std::string_view line = detail::trim(raw);
    if (line.empty()) return;
    if (line.front() == '#') {
      // "#timestamp [ns],..." (EuRoC) declares ns; a header naming "[s]" declares seconds.
      if (!format_known && !seen_data_or_header) {
        if (line.find("[ns]") != std::string_view::npos) {
          log.stamps_in_ns = true;
          format_known = true;
        } else if (line.find("[s]") != std::string_view::npos) {
          log.stamps_in_ns = false;
          format_known = true;
        }
      }
      return;
    }
    detail::split_csv(line, &fields);
    if (!seen_data_or_header && looks_like_header(fields[0].text)) {
      seen_data_or_header = true;  // a plain "t,wx,wy,wz,ax,ay,az" column-name line
      return;
    }
    seen_data_or_header = true;
    auto bad = [&](int column, const std::string& what) {
      const std::string msg = "column " + std::to_string(column) + ": " + what;
      if (!policy.skip_bad) throw InputError(path, line_no, msg);
      log.skipped.add(path.string() + ":" + std::to_string(line_no) + ": " + msg);
    };
    if (fields.size() != 7) {
      bad(1, "expected 7 comma-separated fields 't,wx,wy,wz,ax,ay,az', got " + std::to_string(fields.size()));
      return;
    }
    if (!format_known) {
      // EuRoC stamps are integers of 19 digits; a seconds stamp is a decimal (or a small integer).
      log.stamps_in_ns = all_digits(fields[0].text) && fields[0].text.size() >= 13;
      format_known = true;
    }
    const std::optional<Timestamp> t =
        log.stamps_in_ns ? parse_ns(fields[0].text) : parse_seconds_to_ns(fields[0].text);
    if (!t) {
      bad(fields[0].column, "timestamp " + detail::quoted(fields[0].text) +
                                (log.stamps_in_ns ? " is not an integer of nanoseconds (the file's first record is)"
                                                  : " is not a decimal number of seconds (the file's first record is)"));
      return;
    }
    ImuSample s;
    s.t = *t;
    static const char* kNames[6] = {"wx", "wy", "wz", "ax", "ay", "az"};
    for (int k = 0; k < 6; ++k) {
      const detail::Field& f = fields[k + 1];
      const std::optional<double> v = detail::parse_double(f.text);
      if (!v) {
        bad(f.column, std::string(kNames[k]) + " " + detail::quoted(f.text) + " is not a number");
        return;
      }
      if (!std::isfinite(*v)) {
        bad(f.column, std::string(kNames[k]) + " is " + detail::quoted(f.text) + ", expected a finite number");
        return;
      }
      (k < 3 ? s.gyro[k] : s.accel[k - 3]) = *v;
    }
    if (!log.samples.empty() && s.t <= log.samples.back().t) {
      bad(fields[0].column, "timestamp " + std::string(fields[0].text) +
                                (s.t == log.samples.back().t ? " duplicates" : " is earlier than") +
                                " the stamp of line " + std::to_string(prev_line));
      return;
    }
    prev_line = line_no;
    log.samples.push_back(s);
  });
  return log;
}

void write_imu_csv(const std::filesystem::path& path, const std::vector<ImuSample>& samples) {
  std::string s;
  s.reserve(samples.size() * 150 + 200);
  s += "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
       "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  char buf[256];
  for (size_t i = 0; i < samples.size(); ++i) {
    const ImuSample& m = samples[i];
    if (!m.gyro.allFinite() || !m.accel.allFinite())
      throw InputError(path, 0, "sample " + std::to_string(i) + " (t = " + std::to_string(m.t) +
                                    " ns) has non-finite values; refusing to write it");
    std::snprintf(buf, sizeof buf, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(m.t),
                  m.gyro.x(), m.gyro.y(), m.gyro.z(), m.accel.x(), m.accel.y(), m.accel.z());
    s += buf;
  }
  write_file_atomically(path, s);
}

}  // namespace vinav

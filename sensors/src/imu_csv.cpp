// IMU CSV reader/writer: EuRoC ns stamps (CRLF tolerated) or plain seconds, detected from the first record.
#include "vinav/sensors/imu_csv.h"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "text_parse.h"
#include "vinav/sensors/atomic_file.h"
#include "vinav/sensors/imu_csv_line.h"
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

ImuCsvLineParser::ImuCsvLineParser(std::filesystem::path source, BadRecordPolicy policy)
    : source_(std::move(source)), policy_(policy) {}
ImuCsvLineParser::~ImuCsvLineParser() = default;
ImuCsvLineParser::ImuCsvLineParser(ImuCsvLineParser&&) noexcept = default;
ImuCsvLineParser& ImuCsvLineParser::operator=(ImuCsvLineParser&&) noexcept = default;

std::optional<ImuSample> ImuCsvLineParser::parse(std::string_view raw, int line_no) {
  if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
  const std::string_view line = detail::trim(raw);
  if (line.empty()) return std::nullopt;
  if (line.front() == '#') {
    // "#timestamp [ns],..." (EuRoC) declares ns; a header naming "[s]" declares seconds.
    if (!format_known_ && !seen_data_or_header_) {
      if (line.find("[ns]") != std::string_view::npos) {
        stamps_in_ns_ = true;
        format_known_ = true;
      } else if (line.find("[s]") != std::string_view::npos) {
        stamps_in_ns_ = false;
        format_known_ = true;
      }
    }
    return std::nullopt;
  }
  detail::split_csv(line, &fields_);
  if (!seen_data_or_header_ && looks_like_header(fields_[0].text)) {
    seen_data_or_header_ = true;  // a plain "t,wx,wy,wz,ax,ay,az" column-name line
    return std::nullopt;
  }
  seen_data_or_header_ = true;
  auto bad = [&](int column, const std::string& what) -> std::optional<ImuSample> {
    const std::string msg = "column " + std::to_string(column) + ": " + what;
    if (!policy_.skip_bad) throw InputError(source_, line_no, msg);
    skipped_.add(source_.string() + ":" + std::to_string(line_no) + ": " + msg);
    return std::nullopt;
  };
  if (fields_.size() != 7)
    return bad(1, "expected 7 comma-separated fields 't,wx,wy,wz,ax,ay,az', got " + std::to_string(fields_.size()));
  if (!format_known_) {
    // EuRoC stamps are integers of 19 digits; a seconds stamp is a decimal (or a small integer).
    stamps_in_ns_ = all_digits(fields_[0].text) && fields_[0].text.size() >= 13;
    format_known_ = true;
  }
  const std::optional<Timestamp> t = stamps_in_ns_ ? parse_ns(fields_[0].text) : parse_seconds_to_ns(fields_[0].text);
  if (!t)
    return bad(fields_[0].column,
               "timestamp " + detail::quoted(fields_[0].text) +
                   (stamps_in_ns_ ? " is not an integer of nanoseconds (the stream's first record is)"
                                  : " is not a decimal number of seconds (the stream's first record is)"));
  ImuSample s;
  s.t = *t;
  static const char* kNames[6] = {"wx", "wy", "wz", "ax", "ay", "az"};
  for (int k = 0; k < 6; ++k) {
    const detail::Field& f = fields_[k + 1];
    const std::optional<double> v = detail::parse_double(f.text);
    if (!v) return bad(f.column, std::string(kNames[k]) + " " + detail::quoted(f.text) + " is not a number");
    if (!std::isfinite(*v))
      return bad(f.column, std::string(kNames[k]) + " is " + detail::quoted(f.text) + ", expected a finite number");
    (k < 3 ? s.gyro[k] : s.accel[k - 3]) = *v;
  }
  if (have_last_ && s.t <= last_t_)
    return bad(fields_[0].column, "timestamp " + std::string(fields_[0].text) +
                                      (s.t == last_t_ ? " duplicates" : " is earlier than") + " the stamp of line " +
                                      std::to_string(last_line_));
  have_last_ = true;
  last_t_ = s.t;
  last_line_ = line_no;
  return s;
}

ImuLog read_imu_csv(const std::filesystem::path& path, const BadRecordPolicy& policy) {
  const std::string text = detail::read_text_file(path);
  ImuLog log;
  ImuCsvLineParser parser(path, policy);
  detail::for_each_line(text, [&](int line_no, std::string_view line) {
    if (std::optional<ImuSample> s = parser.parse(line, line_no)) log.samples.push_back(*s);
  });
  log.stamps_in_ns = parser.stamps_in_ns();
  log.skipped = parser.skipped();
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

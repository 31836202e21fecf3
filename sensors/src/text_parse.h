// Internal helpers of the sensors readers: whole-file reading, field splitting with columns, exact numbers.
#pragma once

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "vinav/sensors/errors.h"

namespace vinav::detail {

/// The whole file; InputError(path, 0, ...) when it is missing, a folder, or unreadable.
inline std::string read_text_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, 0, "file not found");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, 0, "is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "read failed");
  return ss.str();
}

/// Calls f(line_number, line) for every line (1-based), with a trailing '\r' removed (CRLF files).
template <typename F>
void for_each_line(const std::string& text, F&& f) {
  size_t pos = 0;
  int number = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    f(++number, line);
    pos = end + 1;
  }
}

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

struct Field {
  std::string_view text;
  int column = 0;  ///< 1-based character column of the field's first character
};

/// Splits on blanks and tabs (and commas, when commas is true: TUM tools treat ',' like a blank). Empty fields
/// between separators are dropped, as the TUM scripts do.
inline void split_blank(std::string_view line, bool commas, std::vector<Field>* out) {
  out->clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (is_space(line[i]) || (commas && line[i] == ','))) ++i;
    if (i >= line.size()) break;
    const size_t start = i;
    while (i < line.size() && !is_space(line[i]) && !(commas && line[i] == ',')) ++i;
    out->push_back(Field{line.substr(start, i - start), static_cast<int>(start) + 1});
  }
}

/// Splits a CSV line on commas, keeping empty fields (so a missing value is reported, not skipped); each field
/// is trimmed of blanks.
inline void split_csv(std::string_view line, std::vector<Field>* out) {
  out->clear();
  size_t start = 0;
  while (true) {
    size_t end = line.find(',', start);
    if (end == std::string_view::npos) end = line.size();
    std::string_view raw = line.substr(start, end - start);
    size_t lead = 0;
    while (lead < raw.size() && is_space(raw[lead])) ++lead;
    out->push_back(Field{trim(raw), static_cast<int>(start + lead) + 1});
    if (end == line.size()) break;
    start = end + 1;
  }
}

/// The double the text denotes (correctly rounded, as Python's float() and strtod), nullopt unless the whole
/// text is a number. "nan"/"inf" parse (to non-finite values) so that callers can say what is wrong.
inline std::optional<double> parse_double(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

inline std::string quoted(std::string_view s) {
  std::string out = "'";
  out.append(s.substr(0, 40));
  if (s.size() > 40) out += "...";
  return out + "'";
}

}  // namespace vinav::detail

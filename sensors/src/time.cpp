// Exact decimal-seconds <-> nanoseconds conversion (no floating point on the way).
#include "vinav/sensors/time.h"

#include <cctype>
#include <cstdio>

namespace vinav {

std::optional<Timestamp> parse_seconds_to_ns(std::string_view s) {
  if (s.empty()) return std::nullopt;
  bool negative = false;
  size_t i = 0;
  if (s[0] == '-' || s[0] == '+') {
    negative = s[0] == '-';
    i = 1;
  }
  Timestamp whole = 0, frac = 0;
  int frac_digits = 0, whole_digits = 0;
  for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i, ++whole_digits) {
    if (whole_digits >= 10) return std::nullopt;  // > 9,999,999,999 s does not fit the ns range we use
    whole = whole * 10 + (s[i] - '0');
  }
  if (i < s.size() && s[i] == '.') {
    ++i;
    for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) {
      if (frac_digits < 9) {
        frac = frac * 10 + (s[i] - '0');
        ++frac_digits;
      } else if (frac_digits == 9 && s[i] >= '5') {
        ++frac;  // round half up at the 10th decimal
        ++frac_digits;
      }
    }
  }
  if (i != s.size() || (whole_digits == 0 && frac_digits == 0)) return std::nullopt;
  for (int d = std::min(frac_digits, 9); d < 9; ++d) frac *= 10;
  const Timestamp ns = whole * 1000000000LL + frac;
  return negative ? -ns : ns;
}

std::string format_ns_as_seconds(Timestamp t) {
  const bool negative = t < 0;
  const unsigned long long a = negative ? static_cast<unsigned long long>(-t) : static_cast<unsigned long long>(t);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%llu.%09llu", negative ? "-" : "", a / 1000000000ULL, a % 1000000000ULL);
  return buf;
}

}  // namespace vinav

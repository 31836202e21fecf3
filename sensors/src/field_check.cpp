// FieldCheck: per-field range checks of option structs with reasons that name the field.
#include "vinav/sensors/field_check.h"

#include <cctype>
#include <cmath>
#include <sstream>

namespace vinav {
namespace {

std::string number_text(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

/// True when text starts with "<field or dotted path>: ", the form of a FieldCheck reason.
bool starts_with_field(const std::string& text) {
  const std::size_t colon = text.find(": ");
  if (colon == std::string::npos || colon == 0) return false;
  for (std::size_t i = 0; i < colon; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (!(std::isalnum(c) || c == '_' || c == '.')) return false;
  }
  return true;
}

}  // namespace

bool Bounds::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Bounds::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return "in " + std::string(lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + (hi_open ? ")" : "]");
  if (has_lo) return (lo_open ? "> " : ">= ") + number_text(lo);
  if (has_hi) return (hi_open ? "< " : "<= ") + number_text(hi);
  return "";
}

FieldCheck& FieldCheck::number(const char* field, double v, const Bounds& bounds, const char* note) {
  if (!ok_ || (std::isfinite(v) && bounds.contains(v))) return *this;
  const std::string range = bounds.describe();
  std::string reason = std::string(field) + ": expected a number";
  if (!range.empty()) reason += " " + range;
  if (note && *note) reason += std::string(" (") + note + ")";
  reason += ", got " + number_text(v);
  if (!std::isfinite(v)) reason += " (values must be finite)";
  fail(reason);
  return *this;
}

FieldCheck& FieldCheck::integer(const char* field, long long v, long long min, long long max) {
  if (!ok_ || (v >= min && v <= max)) return *this;
  std::string reason = std::string(field) + ": expected an integer ";
  if (max == std::numeric_limits<long long>::max())
    reason += ">= " + std::to_string(min);
  else
    reason += "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  fail(reason + ", got " + std::to_string(v));
  return *this;
}

FieldCheck& FieldCheck::rule(const char* field, bool holds, const std::string& what) {
  if (ok_ && !holds) fail(std::string(field) + ": " + what);
  return *this;
}

void FieldCheck::fail(const std::string& reason) {
  ok_ = false;
  if (error_) *error_ = reason;
}

void FieldCheck::fail_member(const char* key, const std::string& why) {
  if (!*key) return fail(why);  // a member whose fields are keys of this struct
  fail(std::string(key) + (starts_with_field(why) ? "." : ": ") + why);
}

}  // namespace vinav

// Exact conversion between text seconds ("1305031102.175304") and integer nanoseconds.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

#include "vinav/sensors/types.h"

namespace vinav {

/// Parses decimal seconds to ns exactly (no double rounding); nullopt if not a plain decimal number.
std::optional<Timestamp> parse_seconds_to_ns(std::string_view text);
/// Seconds with 9 decimals, exact ("1305031102.175304000").
std::string format_ns_as_seconds(Timestamp t);
inline double to_seconds(Timestamp t) { return static_cast<double>(t) * 1e-9; }
inline Timestamp from_seconds(double s) { return static_cast<Timestamp>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }
/// Milliseconds of the steady clock since t0 (stage timings).
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace vinav

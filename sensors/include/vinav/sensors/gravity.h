// The one gravity constant of vinav: the simulator, the strapdown filter and the standstill detector all use it.
#pragma once

namespace vinav {

/// Standard gravity (CGPM 1901), m/s². World z is up, so g_w = (0, 0, −kStandardGravity).
inline constexpr double kStandardGravity = 9.80665;

}  // namespace vinav

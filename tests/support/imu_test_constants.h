// Constants the estimation tests share: the filter's gravity and their 200 Hz IMU step.
#pragma once

#include "vinav/sensors/gravity.h"
#include "vinav/sensors/types.h"

namespace vinav::test {

constexpr double kG = kStandardGravity;
constexpr Timestamp kStep = 5'000'000;  // 200 Hz

}  // namespace vinav::test

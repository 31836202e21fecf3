// The body trajectory at the IMU rate through the keyframe states a smoother solved for.
#pragma once

#include <vector>

#include "vinav/estimation/sins.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// From each state the SINS runs over the IMU samples to the next state's stamp (poses at the state's stamp and at
/// every sample inside the interval; the last state's pose ends the trajectory). With `blend`, the mismatch between
/// that prediction and the next state is spread over the interval exactly as the RTS smoother does it
/// (smooth_trajectory: cubic Hermite on position and velocity, linear on attitude); without, the prediction is kept
/// (causal: what a real-time user of the newest state sees). The IMU log must cover the states' span.
std::vector<StampedPose> imu_rate_trajectory(const std::vector<ImuSample>& imu, const std::vector<NavState>& states,
                                             const SinsOptions& sins, bool blend);

}  // namespace vinav

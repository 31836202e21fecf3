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
/// With `t_end` after the last state, the SINS continues from it to t_end (as the filter's fused.tum does after its
/// last epoch), so that the trajectories cover the same span.
/// `gravity_w`, when given, is the gravity vector in W a graph estimated (its direction; the magnitude is the SINS'):
/// the SINS then runs in the level frame W' with R_w_w'·(0, 0, −|g|) = g_w and its poses are rotated back.
std::vector<StampedPose> imu_rate_trajectory(const std::vector<ImuSample>& imu, const std::vector<NavState>& states,
                                             const SinsOptions& sins, bool blend, const Vec3* gravity_w = nullptr,
                                             Timestamp t_end = 0);

}  // namespace vinav

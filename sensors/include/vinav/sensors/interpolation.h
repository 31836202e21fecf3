// Interpolation at arbitrary stamps: IMU samples linearly, poses by slerp/linear.
#pragma once

#include <optional>
#include <vector>

#include "vinav/sensors/geometry.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// Linear interpolation between two samples at t (a.t <= t <= b.t, a.t < b.t).
ImuSample interpolate_imu(const ImuSample& a, const ImuSample& b, Timestamp t);
/// The sample at t from a sorted log; nullopt outside [front.t, back.t].
std::optional<ImuSample> interpolate_imu(const std::vector<ImuSample>& samples, Timestamp t);
/// The pose at t from a sorted trajectory (slerp + linear); nullopt outside its span or across a gap > max_gap_ns.
std::optional<StampedPose> interpolate_pose(const std::vector<StampedPose>& poses, Timestamp t,
                                            Timestamp max_gap_ns = INT64_MAX);

inline Pose to_pose(const StampedPose& s) { return Pose(s.q, s.p); }
/// The measured pose T_ref_cur (or T_w_c when absolute) as a kernel Pose.
inline Pose to_pose(const PoseMeasurement& m) { return Pose(m.q, m.p); }
inline StampedPose to_stamped(Timestamp t, const Pose& pose) { return StampedPose{t, pose.q, pose.p}; }

}  // namespace vinav

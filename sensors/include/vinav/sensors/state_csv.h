// Reader for the 17-column navigation-state CSV (EuRoC/OpenVINS style): `t[ns],px,py,pz,qw,qx,qy,qz,vx,vy,vz,
// bwx,bwy,bwz,bax,bay,baz` — the reference of the back-end tests (../shared/data/euroc_v1_01_easy/state_20hz.csv).
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/types.h"

namespace vinav {

/// '#' lines are comments, CRLF tolerated. Throws InputError (file, line, column) on a missing file, a row without
/// 17 numeric fields, NaN/inf, a quaternion whose norm is not within 1 ± 1e-3 (renormalised otherwise), or stamps
/// not strictly increasing; with policy.skip_bad, skips and counts such rows (report in *skipped).
std::vector<StateRecord> read_state_csv(const std::filesystem::path& path, const BadRecordPolicy& policy = {},
                                        SkipReport* skipped = nullptr);

/// The record nearest to t within max_dt_ns (binary search on a sorted vector), or nullopt.
std::optional<StateRecord> nearest_state(const std::vector<StateRecord>& states, Timestamp t, Timestamp max_dt_ns);

}  // namespace vinav

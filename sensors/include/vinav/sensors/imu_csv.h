// IMU logs: EuRoC `timestamp[ns],wx,wy,wz,ax,ay,az` (CRLF tolerated) or plain `t[s],wx,wy,wz,ax,ay,az`.
#pragma once

#include <filesystem>
#include <vector>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/types.h"

namespace vinav {

struct ImuLog {
  std::vector<ImuSample> samples;  ///< strictly increasing stamps
  bool stamps_in_ns = true;        ///< which of the two formats the file had (detected from the first record)
  SkipReport skipped;
};

/// Throws InputError (file, line, column) on a missing file, malformed line, NaN/inf, or non-increasing/duplicate
/// stamps; with policy.skip_bad, skips and counts such records instead.
ImuLog read_imu_csv(const std::filesystem::path& path, const BadRecordPolicy& policy = {});

/// Writes the EuRoC form (ns stamps) atomically.
void write_imu_csv(const std::filesystem::path& path, const std::vector<ImuSample>& samples);

}  // namespace vinav

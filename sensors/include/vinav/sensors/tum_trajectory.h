// TUM trajectory files (`t tx ty tz qx qy qz qw`, '#' header naming the frame): read, atomic write, appending writer.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "vinav/sensors/errors.h"
#include "vinav/sensors/types.h"

namespace vinav {

struct TumTrajectory {
  std::string frame;                ///< from a "# frame: <name>" header line, empty if none
  std::vector<StampedPose> poses;   ///< strictly increasing stamps (file order checked, or sorted by tum_tool_semantics)
  std::vector<double> stamps_s;     ///< each stamp exactly as the double the text parses to (for TUM-exact association)
  SkipReport skipped;
};

struct TumReadOptions {
  BadRecordPolicy policy;
  /// TUM tools key by stamp with the later line winning; true reproduces that (sorted, duplicates: last wins).
  bool tum_tool_semantics = false;
};

/// Throws InputError (file, line, what) on a missing file, malformed line, NaN/inf, non-unit-normable quaternion,
/// or non-increasing stamps (unless tum_tool_semantics), or skips and counts with policy.skip_bad.
TumTrajectory read_tum_trajectory(const std::filesystem::path& path, const TumReadOptions& options = {});

/// Writes atomically (temp file + rename); header "# frame: <frame>" and stamps with 9 decimals.
void write_tum_trajectory(const std::filesystem::path& path, const std::vector<StampedPose>& poses,
                          const std::string& frame, const std::string& comment = "");

/// A TUM trajectory written as it comes: the header at construction, then one pose per append(), flushed each
/// time, so that a run that stops (a bad frame, a crash) keeps every pose it had. Same text as write_tum_trajectory.
/// Throws InputError when the file cannot be created or written, or a pose is not finite.
class TumTrajectoryWriter {
 public:
  TumTrajectoryWriter(const std::filesystem::path& path, const std::string& frame, const std::string& comment = "");
  void append(const StampedPose& pose);
  int written() const { return written_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  int written_ = 0;
};

/// The double that the 9-decimal text of t parses to: what stamps_s would hold after a write/read round trip.
double tum_stamp_seconds(Timestamp t);

/// An in-memory trajectory (e.g. a run's estimate) with stamps_s derived by tum_stamp_seconds, so that it is
/// evaluated exactly as the same poses written to a file and read back.
TumTrajectory make_tum_trajectory(std::vector<StampedPose> poses, std::string frame = "");

}  // namespace vinav

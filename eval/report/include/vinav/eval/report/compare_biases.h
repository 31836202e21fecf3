// Bias errors of a run folder's estimates for `vinav compare`: the filter's posterior (filter_covariance.csv) and the
// batch's keyframes (batch_covariance.csv) against reference biases — a state CSV (EuRoC state_20hz.csv) or a
// simulated world's imu_biases.csv — interpolated linearly to each estimate's stamp (IMU clock).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/sensors/types.h"

namespace vinav {

struct BiasReference {
  std::string name;
  std::vector<Timestamp> t;
  std::vector<Eigen::Vector3d> bg, ba;  ///< rad/s, m/s²
  bool empty() const { return t.empty(); }
};

/// A 17-column state CSV, or `timestamp[ns],bgx,bgy,bgz,bax,bay,baz` (vinav simulate world's imu_biases.csv, read by
/// the IMU CSV reader: the same shape). Throws InputError naming file and line.
BiasReference read_bias_reference(const std::filesystem::path& path);

struct BiasComparison {
  std::string source;             ///< the table the estimate comes from, e.g. "batch_covariance.csv"
  std::string estimator;          ///< "filter (posterior at its epochs)", "batch (keyframes)"
  int epochs = 0;                 ///< estimates inside the reference's span
  double gyro_rmse = 0, accel_rmse = 0;  ///< RMS of the error norm, rad/s and m/s²
  Eigen::Vector3d gyro_axis_rmse = Eigen::Vector3d::Zero(), accel_axis_rmse = Eigen::Vector3d::Zero();
};

/// One entry per bias table the folder holds (none: empty).
std::vector<BiasComparison> compare_biases(const std::filesystem::path& run, const BiasReference& reference);

}  // namespace vinav

// ImuNoiseParams validation.
#include "vinav/sensors/imu_params.h"

#include <cmath>
#include <sstream>
#include <utility>

namespace vinav {

namespace {

/// "<field>: expected <what>, got <v>". The reason starts with the field's name, which is also its config
/// key: the loader (eval/config) reports it at that key's line, so the range is written here only.
bool imu_field_error(std::string* error, const char* field, const char* what, double v) {
  if (error) {
    std::ostringstream s;
    s << field << ": expected " << what << ", got " << v;
    *error = s.str();
  }
  return false;
}

}  // namespace

bool ImuNoiseParams::IsValid(std::string* error) const {
  if (!(rate_hz > 0 && rate_hz <= 10000)) return imu_field_error(error, "rate_hz", "a number in (0, 10000]", rate_hz);
  const std::pair<const char*, double> sigmas[] = {
      {"gyro_noise_density", gyro_noise_density},     {"gyro_random_walk", gyro_random_walk},
      {"accel_noise_density", accel_noise_density},   {"accel_random_walk", accel_random_walk},
      {"gyro_bias_init_sigma", gyro_bias_init_sigma}, {"accel_bias_init_sigma", accel_bias_init_sigma}};
  for (const auto& [field, v] : sigmas)
    if (!(v >= 0 && std::isfinite(v))) return imu_field_error(error, field, "a finite number >= 0", v);
  const std::pair<const char*, double> taus[] = {{"gyro_bias_tau", gyro_bias_tau}, {"accel_bias_tau", accel_bias_tau}};
  for (const auto& [field, v] : taus)
    if (!(v >= 0)) return imu_field_error(error, field, "a number >= 0", v);
  return true;
}

}  // namespace vinav

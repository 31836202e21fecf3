// ImuNoiseParams validation.
#include "vinav/sensors/imu_params.h"

#include <cmath>

namespace vinav {

bool ImuNoiseParams::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(rate_hz > 0 && rate_hz <= 10000)) return fail("rate_hz must be in (0, 10000]");
  for (double v : {gyro_noise_density, gyro_random_walk, accel_noise_density, accel_random_walk,
                   gyro_bias_init_sigma, accel_bias_init_sigma})
    if (!(v >= 0 && std::isfinite(v))) return fail("noise densities and sigmas must be finite and >= 0");
  if (!(gyro_bias_tau >= 0 && accel_bias_tau >= 0)) return fail("bias time constants must be >= 0");
  return true;
}

}  // namespace vinav

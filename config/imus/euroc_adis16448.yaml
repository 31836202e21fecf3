# ADIS16448 MEMS IMU of the EuRoC MAV dataset's VI-Sensor (imu0), 200 Hz.
# Source: EuRoC mav0/imu0/sensor.yaml, as quoted in ../shared/data/euroc_v1_01_easy/README.md
# ("Noise parameters"), identical to OpenVINS' config/euroc_mav/kalibr_imu_chain.yaml.
# Continuous-time densities (Kalibr convention). Discrete per-sample sigmas at rate f:
#   white noise: density * sqrt(f); bias random walk: random_walk / sqrt(f) per step.
# EuRoC's T_BS is the identity: the IMU sensor frame is the body frame B.
name: euroc_adis16448
rate_hz: 200.0                    # Hz (EuRoC rate_hz)
gyro_noise_density: 1.6968e-04    # rad/s/sqrt(Hz)  (gyroscope_noise_density)
gyro_random_walk: 1.9393e-05      # rad/s^2/sqrt(Hz) (gyroscope_random_walk)
accel_noise_density: 2.0000e-3    # m/s^2/sqrt(Hz)  (accelerometer_noise_density)
accel_random_walk: 3.0000e-3      # m/s^3/sqrt(Hz)  (accelerometer_random_walk)
gyro_bias_tau: 0.0                # s; 0 = the biases are random walks (EuRoC's model)
accel_bias_tau: 0.0               # s; as above
gyro_bias_init_sigma: 0.01        # rad/s, prior on the initial gyro bias (not in sensor.yaml: vinav's default)
accel_bias_init_sigma: 0.1        # m/s^2, prior on the initial accel bias (not in sensor.yaml: vinav's default)

# EuRoC V1_01_easy (../shared/data/euroc_v1_01_easy): its ADIS16448 densities and the noise scales that fit this log.
#
# vinav's defaults take an IMU file's densities as they are (gyro_noise_scale = accel_noise_scale = 1): exact for
# the simulated worlds, whose noise is drawn from those densities. On the real V1_01 log the datasheet densities
# make the forward EKF over-confident (NIS mean 12.0 for 6-D fixes, ATE 3.65 cm); gyro x3 and accel x10, chosen by
# the innovation likelihood of seed 1, give NIS 6.15 and 3.09 cm (../shared/data/README.md). They describe this
# log's mismatch with its datasheet, not the filter, so they live here and not in the code's defaults.
#   vinav run --imu imu0.csv --poses fixes/fixes_1hz_seed1.tum --init-state state_20hz.csv \
#             --config config/pipelines/euroc_v1_01.yaml --out runs/euroc
imu: ../imus/euroc_adis16448.yaml
filter:
  gyro_noise_scale: 3.0
  accel_noise_scale: 10.0

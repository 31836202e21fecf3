# A pipeline with its camera, IMU and calibration written inline.
camera:
  name: inline_cam
  width: 320
  height: 240
  fx: 262.5
  fy: 262.5
  cx: 159.5
  cy: 119.5
  distortion: [0, 0, 0, 0, 0]
  depth_scale: 1000
imu:
  rate_hz: 400
  gyro_noise_density: 1.0e-4
  gyro_random_walk: 1.0e-5
  accel_noise_density: 1.0e-3
  accel_random_walk: 1.0e-4
calibration:
  T_b_c:
    - [ 0.0,  0.0, 1.0,  0.05]
    - [-1.0,  0.0, 0.0, -0.02]
    - [ 0.0, -1.0, 0.0,  0.10]
    - [ 0.0,  0.0, 0.0,  1.0 ]
  td_s: -0.003

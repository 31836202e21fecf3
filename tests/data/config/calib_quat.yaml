# Camera-IMU calibration as quaternion + translation: camera optical frame (x right, y down, z forward)
# in a body frame with x forward, y left, z up, lever arm (5, -2, 10) cm; td 12.5 ms.
T_b_c:
  q_xyzw: [-0.5, 0.5, -0.5, 0.5]
  p: [0.05, -0.02, 0.10]
td_s: 0.0125

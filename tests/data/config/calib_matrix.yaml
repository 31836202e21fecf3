# The same calibration as calib_quat.yaml, written as a 4x4 matrix (rows).
T_b_c:
  - [ 0.0,  0.0, 1.0,  0.05]
  - [-1.0,  0.0, 0.0, -0.02]
  - [ 0.0, -1.0, 0.0,  0.10]
  - [ 0.0,  0.0, 0.0,  1.0 ]
td_s: 0.0125

# vinav default pipeline: every key the pipeline loader knows, each at the default of its options struct.
#
# Loaded by eval's load_pipeline (eval/include/vinav/eval/config.h). A pipeline file only needs the keys it
# changes: a missing key keeps the struct's default. Unknown keys, wrong types and out-of-range values are
# errors naming file, line and key. Numbers must be finite; booleans are true or false; quoted values are strings.
# tests/eval/config_pipeline_test.cpp checks that this file loads to exactly the structs' defaults and lists
# every key, so it cannot drift from the code: when a default changes in a header, change it here too.
#
# Sensors: camera, imu and calibration are each a path to a file of their own (relative to this file's
# folder) or the same keys inline. The filter's IMU model is the imu section and the coupling's extrinsic
# and time offset are the calibration's (they are not repeated in filter / coupling).
# Then the options sections, nested as the structs are: features, vo, filter, coupling, fusion, alignment.

# TUM RGB-D Freiburg 1 colour camera: the data at hand (../shared/data/tum_fr1_xyz).
camera: ../cameras/tum_fr1.yaml
# EuRoC ADIS16448 densities: the real IMU log at hand (../shared/data/euroc_v1_01_easy). For an Xsens
# MTi-class unit use ../imus/xsens_mti.yaml.
imu: ../imus/euroc_adis16448.yaml
# Camera-IMU extrinsic and clock offset. Identity: for fixes already in the body frame and for data sets
# without a camera-IMU calibration. T_b_c may also be a 4x4 matrix (4 rows of 4); see config.h.
calibration:
  T_b_c:                                      # camera optical frame C in body B
    q_xyzw: [0.0, 0.0, 0.0, 1.0]              # Hamilton quaternion x y z w
    p: [0.0, 0.0, 0.0]                        # m
  td_s: 0.0                                   # s, t_imu = t_cam + td

features:                                     # feature extraction (frontend/feature_factory.h)
  method: default                             # default | paper | radial | sift | orb
  preprocessing: auto                         # input channel: auto | grey | E | H | C_lambda
  detector:                                   # our DoG detector (default, paper, radial)
    octaves: 0                                # 0 = as many as fit
    layers_per_octave: 3                      # DoG layers searched per octave (SIFT's s)
    sigma: 0.8                                # blur of each octave's first Gaussian, octave px
    assumed_blur: 0.5                         # blur already in the input image, px (< sigma)
    upsample: false                           # add an octave at twice the resolution (slower)
    contrast_threshold: 0.025                 # |D| >= this / layers_per_octave (image in [0, 1])
    edge_threshold: 10.0                      # principal-curvature ratio r
    refine_iterations: 5                      # quadratic (x, y, scale) refinement steps
    border: 5                                 # no extrema closer to an octave's border, octave px
    max_keypoints: 3000                       # strongest kept after bucketing, 0 = unlimited
    grid_cols: 8                              # bucketing grid columns (0 with grid_rows 0: none)
    grid_rows: 6                              # bucketing grid rows
  ring:                                       # ring descriptor (radial only)
    variant: radial                           # paper (sorted bins, fixed radius) | radial (RIFT-style)
    rings: 4                                  # concentric rings (paper: 8)
    angle_bins: 16                            # orientation bins per ring (paper: 8)
    radius_px: 8.0                            # paper: fixed disc radius, input px
    radius_sigmas: 20.0                       # radial: disc radius in keypoint sigmas
    equal_area_rings: false                   # ring edges at R*sqrt(i/n) instead of R*i/n
    soft_rings: true                          # radial: interpolate between neighbouring rings
    soft_angles: true                         # radial: interpolate between neighbouring angle bins
    weight_sigma: 0.5                         # Gaussian weight sigma / disc radius (eq. 9)
    samples: 35                               # radial: disc sampled on samples x samples points
    polar_sampling: false                     # radial: polar sampling grid instead
    harmonics: 0                              # radial: angular harmonics per bin, 0 = plain histogram
    harmonic_weight: 1.0                      # weight of the harmonic block
    clamp: 0.2                                # SIFT normalisation clamp
    quantise: false                           # 8-bit components (512 x value, as SIFT) instead of floats
  c_lambda_epsilon: 0.039215688               # epsilon of C_lambda = E_lambda/(E + eps)
  opencv:                                     # cv::SIFT / cv::ORB
    max_features: 0                           # sift/orb: keypoints kept, 0 = unlimited (ORB: 2000)
    sift_contrast_threshold: 0.04             # cv::SIFT contrastThreshold
    sift_edge_threshold: 10.0                 # cv::SIFT edgeThreshold

vo:                                           # visual odometry (frontend/visual_odometry.h)
  mode: frame_to_keyframe                     # frame_to_keyframe | frame_to_frame
  matching:                                   # descriptor matching for the initial guess
    ratio: 0.8                                # Lowe's ratio best/second best; 1 disables it
    mutual_check: false                       # keep a match only if it is also best the other way
  depth:                                      # how depth is read at a keypoint
    bilinear: false                           # bilinear depth (4 valid, agreeing neighbours) instead of nearest
    max_relative_jump: 0.05                   # |z_i - z_j| / z allowed among the bilinear neighbours
  ransac:                                     # 3-point RANSAC + refit
    confidence: 0.999                         # probability of one all-inlier sample
    min_iterations: 20                        # samples drawn at least
    max_iterations: 2000                      # samples drawn at most
    inlier_sigmas: 3.0                        # inlier below this many point sigmas ...
    min_threshold_m: 0.004                    # ... or below this floor, m
    min_matches: 6                            # fewer pairs: TooFewMatches
    min_inliers: 10                           # fewer inliers: TooFewInliers
    min_sample_spread: 0.02                   # m; thinner samples are skipped
    refit_rounds: 2                           # refit on inliers, re-select, refit ...
    refit:                                    # absolute orientation of the refit
      method: closed_form                     # closed_form (Umeyama) | paper (angle adjustment) | four_point
      estimate_scale: false                   # similarity instead of rigid (must be false for RANSAC)
      max_iterations: 30                      # paper: Gauss-Newton iterations at most
      tolerance: 1e-13                        # paper: stop below this correction
      neighbourhood: 3                        # four_point: neighbours averaged per point
      degenerate_ratio: 1e-06                 # collinear when 2nd spread < this x 1st
    seed: 42                                  # fixed seed: runs repeat exactly
  pixel_sigma: 1.0                            # keypoint noise entering the 3-D point sigma, px
  covariance_scale: 5.5                       # variance factor on each frame-to-keyframe covariance (NEES-calibrated)
  keyframe_shared_fraction: 0.62              # share of it that is the keyframe's point error, cancelling between frames on one keyframe
  jitter_min_ratio: 4.0                       # scale the covariance by the frames' seen/predicted error from this ratio on (0 = off)
  refine: true                                # reprojection refinement (frame_to_keyframe only)
  refinement:                                 # motion-only reprojection refinement
    max_iterations: 8                         # Gauss-Newton iterations per round
    rounds: 3                                 # solve, drop outliers, solve again ...
    huber_px: 1.5                             # Huber threshold, px
    outlier_px: 4.0                           # dropped beyond this after a round, px
    min_depth_m: 0.1                          # closer points are skipped, m
    min_observations: 15                      # fewer inliers: refinement fails
    max_correction_m: 0.1                     # refused beyond this from the initial pose, m
    max_correction_rad: 0.15                  # ... or rotated more than this, rad
  local_keyframes: 5                          # keyframes nearest in pose used to refine
  guided_initial_radius_px: 40.0              # initial match within this of the predicted projection, px (0 = full)
  guided_initial_min_inliers: 40              # ... full matching below this many RANSAC inliers
  guided_radius_px: 10.0                      # search radius around a projected point, px
  guided_ratio: 0.8                           # ratio test among those candidates
  guided_distance_factor: 2.0                 # and distance <= this x median inlier distance
  rotation_weight_m_per_rad: 0.5              # pose distance = |dp| + w * angle
  keyframe_translation_m: 0.1                 # new keyframe when the nearest is farther, m ...
  keyframe_rotation_rad: 0.15                 # ... or rotated more, rad ...
  keyframe_min_inliers: 100                   # ... or fewer inliers ...
  keyframe_min_inlier_ratio: 0.25             # ... or inliers / its points below this
  max_keyframes: 40                           # 0 = keep all
  constant_velocity_prediction: true          # predict with the last motion to pick the keyframe
  depth_time_compensation: false              # depth taken at another instant than colour: move its points to the colour instant
  restart_after_failures: 3                   # lost: restart after this many failed frames in a row (0 = never) ...
  restart_after_s: 2.0                        # ... or a frame this long after the last good one, s (0 = never)
  restart_min_points: 50                      # a restarting frame needs this many points with depth
  relative_interval_s: 0.33                   # a relative motion for the filter once this long after the last one, s
                                              # (30 Hz: every 10th frame; 0 = every frame)

filter:                                       # error-state AFEKF (estimation/filter.h)
  gyro_noise_scale: 1.0                       # x gyro white-noise density in Q
  accel_noise_scale: 1.0                      # x accel white-noise density in Q
  q_scale: 1.0                                # x the whole Q
  sins:                                       # strapdown mechanisation
    gravity: constant                         # constant | normal (Somigliana at latitude, height)
    gravity_mps2: 9.80665                     # |g| of the constant model, m/s^2
    earth_rate: false                         # include Earth rotation (needs latitude, heading)
    latitude_deg: 0.0                         # geodetic latitude, deg
    height_m: 0.0                             # ellipsoidal height of the world origin, m
    heading_deg: 0.0                          # true heading of world x, deg from north
    coning_sculling: true                     # false = first-order increments (comparison only)
  fading:                                     # adaptive fading factor
    mode: off                                 # off = plain EKF (same code) | single | group
    rho: 0.95                                 # forgetting factor of V (0.95: ~20 epochs)
    beta: 1.0                                 # softening factor on R in N = V - HQH' - beta R
    lambda_max: 10.0                          # lambda clamped to [1, lambda_max]
    strong_tracking_memory: false             # classic (rho V + nu nu')/(1 + rho) (literature)
  robust:                                     # treatment of large-NIS epochs
    mode: huber                               # off | huber | hard_gate
    weight: huber                             # huber: R x sqrt(NIS / c) | redescending: R x NIS / c
    huber_probability: 0.99                   # c = chi2(dof, p): above it R is down-weighted
    reject_probability: 0.999999999           # gross-outlier threshold chi2(dof, p)
    allow_consecutive_rejections: false       # false: never reject two epochs in a row
    gross_twice_is_mismatch: true             # two gross epochs in a row: apply as is until NIS <= c (model mismatch)
    no_rejection_after_coast_s: 2.0           # no measurement update for longer (s): a gross epoch is Huber-weighted, not rejected (0: off)
  max_clones: 4                               # stochastic clones kept (relative coupling)
  max_iterations: 1                           # 1 = EKF; above: iterated EKF, pose measurements re-linearised

coupling:                                     # loose coupling (estimation/coupling.h)
  mode: auto                                  # auto (VO: relative, fixes: absolute) | absolute (the paper's) | relative (by clone) | offset (VO world's offset a state)
  world_is_filter_world: false                # true: fixes already in W; false: VO, anchored
  reanchor_after_failure: true                # absolute: re-anchor after a VO failure

fusion:                                       # the fusion driver (estimation/fusion.h)
  zupt: false                                 # zero-velocity updates while the IMU detects standstill
  zupt_sigma_mps: 0.01                        # sigma of the zero-velocity update per axis, m/s
  zupt_period_s: 0.1                          # at most one zero-velocity update per period, s
  ground_vehicle: false                       # a wheeled robot: no sideways or vertical body velocity
  ground_vehicle_sigma_mps: 0.02              # sigma of each zero body-velocity component, m/s
  ground_vehicle_period_s: 0.1                # one motion-constraint update per period, s
  standstill:                                 # the zero-velocity updates' standstill detector
    window_s: 0.5                             # sliding window, s
    gyro_std_max: 0.01                        # rad/s, per-axis std over the window
    accel_std_max: 0.08                       # m/s^2, per-axis std over the window
    gravity_tolerance: 0.5                    # m/s^2, | |mean f| - g | below this
    gravity_mps2: 9.80665                     # m/s^2
  record_imu_rate: true                       # keep the body pose after every IMU sample (fused.tum)
  record_covariance: false                    # keep the 15x15 posterior of every epoch (NEES studies)

alignment:                                    # static coarse alignment (estimation/alignment.h)
  standstill:                                 # standstill detector
    window_s: 0.5                             # sliding window, s
    gyro_std_max: 0.01                        # rad/s, per-axis std over the window
    accel_std_max: 0.08                       # m/s^2, per-axis std over the window
    gravity_tolerance: 0.5                    # m/s^2, | |mean f| - g | below this
    gravity_mps2: 9.80665                     # m/s^2
  min_static_s: 1.0                           # static window at least this long, s
  search_s: 30.0                              # looked for within this span from the start, s
  yaw_rad: 0.0                                # initial heading (unobservable when static), rad

# kinect:                                     # `vinav live` only: overrides of the Kinect v1 calibration (eval/config
#                                             # kinect_config.h; absent keys keep the defaults of sensors/live
#                                             # kinect_calibration.h), each key optional:
#   ir: {width: 640, height: 480, fx: 594.214, fy: 591.040, cx: 339.308, cy: 242.739, distortion: [0, 0, 0, 0, 0]}
#   T_rgb_ir: {q_xyzw: [qx, qy, qz, qw], p: [0.01999, -0.00074, -0.01092]}   # x_rgb = T_rgb_ir * x_ir, m
#   disparity_c0: 3.3309495161                # z = 1 / (c0 + c1 * raw), 1/m, > 0
#   disparity_c1: -0.0030711016               # 1/m per raw unit, < 0

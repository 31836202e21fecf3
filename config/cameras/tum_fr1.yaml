# TUM RGB-D benchmark, Freiburg 1 sequences (fr1/*): Kinect v1 colour camera, 640x480.
# Source: the TUM RGB-D "File Formats" page, "Intrinsic Camera Calibration of the Kinect"
# (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats), row "Freiburg 1 RGB".
# The fr1 images are NOT undistorted: use these distortion coefficients on the colour image.
# The depth images are registered to the colour image and scaled by 5000 (5000 = 1 m).
name: tum_fr1
width: 640                 # px
height: 480                # px
fx: 517.306408             # px
fy: 516.469215             # px
cx: 318.643040             # px
cy: 255.313989             # px
distortion: [0.262383, -0.953104, -0.005358, 0.002628, 1.163314]  # k1 k2 p1 p2 k3 (OpenCV order)
depth_scale: 5000.0        # raw depth units per metre (TUM)
depth_min: 0.5             # m, nearest depth used
depth_max: 4.5             # m, farthest depth used
depth_sigma_coeff: 1.425e-3  # 1/m, sigma_z = coeff * z^2 (Khoshelham & Elberink 2012)
# Per-frame disparity error of these Kinect frames, [offset, x tilt, y tilt] in 1/m: delta(1/z) = b0 + b1*x + b2*y
# (x = (u - cx)/fx, y = (v - cy)/fy), drawn anew in every depth frame. Measured on fr1_xyz's own depth images,
# without ground truth: keyframe pairs' depth disagreement (make accuracy -> vo_depth_error_accuracy,
# ResidualStructureWithoutGroundTruth). The VO's covariance carries its effect on the poses.
frame_disparity_sigma: [7.6e-3, 6.5e-3, 14.9e-3]

# TUM RGB-D benchmark, Freiburg 2 sequences (fr2/*): Kinect v1 colour camera, 640x480.
# Source: the TUM RGB-D "File Formats" page, "Intrinsic Camera Calibration of the Kinect"
# (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats), row "Freiburg 2 RGB".
# The fr2 images are NOT undistorted: use these distortion coefficients on the colour image.
# The depth images are registered to the colour image and scaled by 5000 (5000 = 1 m).
name: tum_fr2
width: 640                 # px
height: 480                # px
fx: 520.908620             # px
fy: 521.007327             # px
cx: 325.141442             # px
cy: 249.701764             # px
distortion: [0.231222, -0.784899, -0.003257, -0.000105, 0.917205]  # k1 k2 p1 p2 k3 (OpenCV order)
depth_scale: 5000.0        # raw depth units per metre (TUM)
depth_min: 0.5             # m, nearest depth used
depth_max: 4.5             # m, farthest depth used
depth_sigma_coeff: 1.425e-3  # 1/m, sigma_z = coeff * z^2 (Khoshelham & Elberink 2012)

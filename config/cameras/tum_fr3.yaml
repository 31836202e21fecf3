# TUM RGB-D benchmark, Freiburg 3 sequences (fr3/*): colour camera, 640x480.
# Source: the TUM RGB-D "File Formats" page, "Intrinsic Camera Calibration of the Kinect"
# (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats), row "Freiburg 3 RGB".
# The dataset lists zero distortion for fr3: its images were undistorted by the dataset's authors.
# The depth images are registered to the colour image and scaled by 5000 (5000 = 1 m).
name: tum_fr3
width: 640                 # px
height: 480                # px
fx: 535.4                  # px
fy: 539.2                  # px
cx: 320.1                  # px
cy: 247.6                  # px
distortion: [0.0, 0.0, 0.0, 0.0, 0.0]  # k1 k2 p1 p2 k3: none (images pre-undistorted)
depth_scale: 5000.0        # raw depth units per metre (TUM)
depth_min: 0.5             # m, nearest depth used
depth_max: 4.5             # m, farthest depth used
depth_sigma_coeff: 1.425e-3  # 1/m, sigma_z = coeff * z^2 (Khoshelham & Elberink 2012)

# Microsoft Kinect v1 (and other PrimeSense-class sensors) with no per-device calibration: the
# nominal intrinsics that OpenNI/ROS use for a 640x480 colour image (f = 525 px, principal point at
# the image centre, (w - 1)/2 and (h - 1)/2), and no distortion. The TUM benchmark calls this the
# "ROS default". Use it for an uncalibrated Kinect until the device is calibrated.
# Equal to CameraModel's defaults (a test checks this).
name: kinect_v1_default
width: 640                 # px
height: 480                # px
fx: 525.0                  # px
fy: 525.0                  # px
cx: 319.5                  # px
cy: 239.5                  # px
distortion: [0.0, 0.0, 0.0, 0.0, 0.0]  # k1 k2 p1 p2 k3: none
depth_scale: 5000.0        # raw depth units per metre, as in the TUM PNGs (a depth image in mm would be 1000)
depth_min: 0.5             # m, nearest depth used
depth_max: 4.5             # m, farthest depth used
depth_sigma_coeff: 1.425e-3  # 1/m, sigma_z = coeff * z^2 (Khoshelham & Elberink 2012)

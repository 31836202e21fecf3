# A pipeline that names its camera, IMU and calibration files (relative to this file's folder).
camera: ../../../config/cameras/tum_fr1.yaml
imu: ../../../config/imus/euroc_adis16448.yaml
calibration: calib_quat.yaml

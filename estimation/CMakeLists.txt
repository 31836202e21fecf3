# vinav_estimation: SINS, error-state AFEKF, loose coupling, Ceres smoother, 2-D SLAM. Depends on sensors only.
vinav_library(vinav_estimation estimation)
target_link_libraries(vinav_estimation PUBLIC vinav_sensors Ceres::ceres)

# vinav_frontend: image features, matching, geometry, visual odometry. Depends on sensors only.
vinav_library(vinav_frontend frontend)
target_link_libraries(vinav_frontend PUBLIC vinav_sensors ${OpenCV_LIBS} Ceres::ceres TBB::tbb)

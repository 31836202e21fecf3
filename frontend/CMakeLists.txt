# vinav_frontend: image decoding, features, matching, geometry, RANSAC, visual odometry. Depends on sensors only.
vinav_library(vinav_frontend frontend)
target_link_libraries(vinav_frontend PUBLIC vinav_sensors ${OpenCV_LIBS} TBB::tbb)
target_include_directories(vinav_frontend PUBLIC ${OpenCV_INCLUDE_DIRS})

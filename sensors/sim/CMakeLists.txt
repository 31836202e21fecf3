# vinav_sim: the simulated world (trajectories, IMU synthesis, textured scene, ray-cast renderer, data-set writer).
vinav_library(vinav_sim sensors/sim)
target_link_libraries(vinav_sim PUBLIC vinav_sensors ${OpenCV_LIBS} TBB::tbb)
target_include_directories(vinav_sim PUBLIC ${OpenCV_INCLUDE_DIRS})

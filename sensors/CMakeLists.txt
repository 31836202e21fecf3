# vinav_sensors: measurement types, geometry kernel, dataset readers, interpolation, simulated worlds.
vinav_library(vinav_sensors sensors)
target_link_libraries(vinav_sensors PUBLIC Eigen3::Eigen ${OpenCV_LIBS} TBB::tbb)
target_include_directories(vinav_sensors PUBLIC ${OpenCV_INCLUDE_DIRS})

# vinav_sensors: measurement types (no image decoding), geometry kernel, time, errors, readers, interpolation.
# The lowest layer: Eigen only.
vinav_library(vinav_sensors sensors)
target_link_libraries(vinav_sensors PUBLIC Eigen3::Eigen)

add_subdirectory(sim)
add_subdirectory(live)

# vinav_estimation: SINS, error-state (AF)EKF, loose coupling, RTS smoother. Depends on sensors only (no images).
vinav_library(vinav_estimation estimation)
target_link_libraries(vinav_estimation PUBLIC vinav_sensors)

add_subdirectory(slam2d)
add_subdirectory(graph)

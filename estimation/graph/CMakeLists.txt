# vinav_graph: IMU preintegration, Ceres factors, sliding-window smoother and full batch. Depends on estimation.
vinav_library(vinav_graph estimation/graph)
target_link_libraries(vinav_graph PUBLIC vinav_estimation Ceres::ceres)

# vinav_run: the pipelines (VO over a data set, fusion with an IMU) as library calls, and the run folder.
vinav_library(vinav_run eval/run)
target_link_libraries(vinav_run PUBLIC vinav_config vinav_metrics vinav_frontend vinav_estimation vinav_graph
                      nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
target_compile_definitions(vinav_run PUBLIC VINAV_VERSION="${PROJECT_VERSION}")

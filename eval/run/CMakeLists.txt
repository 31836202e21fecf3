# vinav_run: the pipelines (VO over a data set, fusion with an IMU) as library calls, and the run folder.
# run_live takes its sources as callables and never opens a device itself: no vinav_live here (the Kinect's counts
# for summary.json are turned into JSON by the CLI, eval/cli/kinect_counts.h).
vinav_library(vinav_run eval/run)
target_link_libraries(vinav_run PUBLIC vinav_config vinav_metrics vinav_frontend vinav_estimation vinav_graph
                      nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
target_compile_definitions(vinav_run PUBLIC VINAV_VERSION="${PROJECT_VERSION}")

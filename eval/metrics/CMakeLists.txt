# vinav_metrics: ATE/RPE and alignment exactly as the TUM scripts.
vinav_library(vinav_metrics eval/metrics)
target_link_libraries(vinav_metrics PUBLIC vinav_sensors nlohmann_json::nlohmann_json PRIVATE fmt::fmt)

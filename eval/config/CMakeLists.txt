# vinav_config: the YAML reader and the loaders of cameras, IMUs, calibrations and pipelines. yaml-cpp stays private.
vinav_library(vinav_config eval/config)
target_link_libraries(vinav_config PUBLIC vinav_sensors vinav_frontend vinav_estimation PRIVATE yaml-cpp fmt::fmt)

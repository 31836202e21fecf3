# vinav_eval: metrics, config loading, pipelines, experiments, reports; and the `vinav` executable.
file(GLOB_RECURSE eval_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(vinav_eval STATIC ${eval_sources})
target_include_directories(vinav_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vinav_eval PUBLIC vinav_sensors vinav_frontend vinav_estimation
                      yaml-cpp CLI11::CLI11 fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json
                      PkgConfig::FREENECT)
target_compile_definitions(vinav_eval PUBLIC VINAV_VERSION="${PROJECT_VERSION}")

add_executable(vinav main.cpp)
target_link_libraries(vinav PRIVATE vinav_eval)
set_target_properties(vinav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

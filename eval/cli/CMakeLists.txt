# The `vinav` executable: main.cpp and one cli_<command>.cpp per subcommand — the only place CLI11 is used.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(vinav ${cli_sources})
target_link_libraries(vinav PRIVATE vinav_report vinav_run vinav_sim vinav_live CLI11::CLI11 fmt::fmt)
set_target_properties(vinav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

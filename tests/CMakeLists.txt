# Tests: one GoogleTest program per part (tests/<part>/*_test.cpp links vinav_<part> only), accuracy runs on real
# data (tests/accuracy/*_accuracy.cpp, label "accuracy") and Google Benchmarks (tests/bench/*_bench.cpp, label "bench").
find_package(GTest REQUIRED)
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(FATAL_ERROR "vinav's benchmarks need Google Benchmark: install the Debian package 'libbenchmark-dev'.")
endif()
include(GoogleTest)

set(VINAV_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_library(vinav_test_support INTERFACE)
target_include_directories(vinav_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(vinav_test_support INTERFACE
  VINAV_TEST_DATA_DIR="${VINAV_TEST_DATA_DIR}" VINAV_SHARED_DATA="${VINAV_SHARED_DATA}"
  VINAV_BINARY="${CMAKE_BINARY_DIR}/vinav")
# Live tests replay fakenect recordings in a child process through Debian's fakenect build of libfreenect.
pkg_get_variable(FREENECT_LIBDIR libfreenect libdir)
target_compile_definitions(vinav_test_support INTERFACE VINAV_FAKENECT_DIR="${FREENECT_LIBDIR}/fakenect")

# vinav_test_suite(part library...): tests/<part>/*_test.cpp as one program linking the given libraries.
function(vinav_test_suite part)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/*_test.cpp)
  if(NOT test_sources)
    return()
  endif()
  add_executable(vinav_${part}_tests ${test_sources})
  target_link_libraries(vinav_${part}_tests PRIVATE ${ARGN} vinav_test_support GTest::gtest_main GTest::gmock TBB::tbb)
  gtest_discover_tests(vinav_${part}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 300)
endfunction()

vinav_test_suite(sensors vinav_sensors)
vinav_test_suite(sim vinav_sim)
vinav_test_suite(live vinav_live vinav_sim)
# Frontend tests score the VO with the TUM metrics (vinav_metrics) instead of a copy of them.
vinav_test_suite(frontend vinav_frontend vinav_metrics)
vinav_test_suite(estimation vinav_estimation)
vinav_test_suite(graph vinav_graph)
vinav_test_suite(slam2d vinav_slam2d)
vinav_test_suite(metrics vinav_metrics)
vinav_test_suite(config vinav_config)
vinav_test_suite(run vinav_run vinav_sim)  # the live pipeline test runs on a simulated world
vinav_test_suite(report vinav_report)
# The CLI suite runs the `vinav` binary end to end and reads what it wrote with the libraries.
vinav_test_suite(cli vinav_report vinav_sim vinav_live)
if(TARGET vinav_cli_tests)
  add_dependencies(vinav_cli_tests vinav)
endif()

# libFuzzer entry points (tests/fuzz/*_fuzz.cpp), built on request (--target xsens_mt_fuzz) and only where the
# compiler supports -fsanitize=fuzzer (clang). The parser sources are compiled into the target so that libFuzzer sees
# their coverage. Never part of make test; the deterministic mutation tests (tests/live/imu_parser_fuzz_test.cpp) are.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
check_cxx_source_compiles("#include <cstddef>
#include <cstdint>
extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }" VINAV_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
if(VINAV_HAVE_LIBFUZZER)
  add_executable(xsens_mt_fuzz EXCLUDE_FROM_ALL fuzz/xsens_mt_fuzz.cpp ${PROJECT_SOURCE_DIR}/sensors/live/src/xsens_mt.cpp
                               ${PROJECT_SOURCE_DIR}/sensors/src/imu_csv.cpp)
  target_include_directories(xsens_mt_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/sensors/live/include)
  target_compile_options(xsens_mt_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(xsens_mt_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(xsens_mt_fuzz PRIVATE vinav_sensors)
endif()

option(VINAV_BUILD_SLOW_CHECKS "Define the accuracy runs and benchmarks" ON)
if(VINAV_BUILD_SLOW_CHECKS)
  # Not part of the default build, so that `make test` compiles only what it runs: `make accuracy` / `make bench`
  # build them (targets accuracy_programs, bench_programs; check_programs = both, which .ci/run compiles too).
  add_custom_target(accuracy_programs)
  add_custom_target(bench_programs)
  add_custom_target(check_programs)
  add_dependencies(check_programs accuracy_programs bench_programs)
  # vinav_check_program(kind name library...): tests/<kind>/<name>.cpp, labelled <kind>, linking the given libraries.
  function(vinav_check_program kind name)
    add_executable(${name} EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/${name}.cpp)
    add_dependencies(${kind}_programs ${name})
    target_link_libraries(${name} PRIVATE ${ARGN} vinav_test_support)
    if(kind STREQUAL "bench")
      target_link_libraries(${name} PRIVATE benchmark::benchmark benchmark::benchmark_main)
      add_test(NAME ${name} COMMAND ${name} --benchmark_counters_tabular=true)
    else()
      target_link_libraries(${name} PRIVATE GTest::gtest_main)
      add_test(NAME ${name} COMMAND ${name})
    endif()
    set_tests_properties(${name} PROPERTIES LABELS ${kind} TIMEOUT 3600)
  endfunction()

  # Accuracy runs on ../shared/data (make accuracy).
  vinav_check_program(accuracy euroc_fusion_accuracy vinav_report)
  vinav_check_program(accuracy features_accuracy vinav_frontend)
  vinav_check_program(accuracy slam2d_accuracy vinav_report)
  vinav_check_program(accuracy vo_accuracy vinav_run)
  vinav_check_program(accuracy fusion_vo_accuracy vinav_run)
  vinav_check_program(accuracy vo_error_sources_accuracy vinav_run)
  vinav_check_program(accuracy vo_depth_error_accuracy vinav_run vinav_sim)
  vinav_check_program(accuracy fusion_nees_accuracy vinav_sim vinav_estimation)
  vinav_check_program(accuracy graph_accuracy vinav_graph)
  vinav_check_program(accuracy graph_stopping_accuracy vinav_graph)
  vinav_check_program(accuracy graph_td_accuracy vinav_graph vinav_sim)
  vinav_check_program(accuracy graph_nees_accuracy vinav_graph vinav_sim)
  vinav_check_program(accuracy graph_sim_accuracy vinav_graph vinav_sim)
  vinav_check_program(accuracy compare_nees_accuracy vinav_report)
  vinav_check_program(accuracy filter_batch_nees_accuracy vinav_report vinav_sim)
  vinav_check_program(accuracy fusion_start_accuracy vinav_graph vinav_sim)
  vinav_check_program(accuracy graph_vo_accuracy vinav_report)
  # Benchmarks, each against its reference in the same process (make bench).
  vinav_check_program(bench backend_bench vinav_estimation)
  vinav_check_program(bench features_bench vinav_frontend)
  vinav_check_program(bench vo_bench vinav_run)
  vinav_check_program(bench graph_bench vinav_graph vinav_sim)
  vinav_check_program(bench refinement_bench vinav_frontend Ceres::ceres)
  vinav_check_program(bench orientation_bench vinav_frontend Ceres::ceres)
  vinav_check_program(bench live_replay_bench vinav_run vinav_sim)
  vinav_check_program(bench vo_soak_bench vinav_run)
endif()

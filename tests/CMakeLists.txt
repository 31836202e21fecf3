# Tests: one GoogleTest program per library (tests/<library>/*_test.cpp), accuracy runs on real data
# (tests/accuracy/*_accuracy.cpp, label "accuracy") and Google Benchmarks (tests/bench/*_bench.cpp, label "bench").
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

foreach(lib sensors live frontend estimation graph eval)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/*_test.cpp)
  if(test_sources)
    add_executable(vinav_${lib}_tests ${test_sources})
    # Each suite links only the library it tests, so one library's work in progress does not block another's tests.
    target_link_libraries(vinav_${lib}_tests PRIVATE vinav_${lib} vinav_test_support GTest::gtest_main GTest::gmock)
    if(lib STREQUAL "eval")
      add_dependencies(vinav_${lib}_tests vinav)  # eval tests also run the CLI
    endif()
    gtest_discover_tests(vinav_${lib}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 300)
  endif()
endforeach()

# The live tests replay fakenect recordings in a child process through Debian's fakenect libfreenect build.
if(TARGET vinav_live_tests)
  pkg_get_variable(FREENECT_LIBDIR libfreenect libdir)
  target_compile_definitions(vinav_live_tests PRIVATE VINAV_FAKENECT_DIR="${FREENECT_LIBDIR}/fakenect")
endif()

option(VINAV_BUILD_SLOW_CHECKS "Build the accuracy runs and benchmarks" ON)
if(VINAV_BUILD_SLOW_CHECKS)
# Accuracy runs: each file is its own GoogleTest program on ../shared/data.
file(GLOB accuracy_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/accuracy/*_accuracy.cpp)
foreach(src ${accuracy_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vinav_eval vinav_graph vinav_test_support GTest::gtest_main)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS accuracy TIMEOUT 3600)
endforeach()

# Benchmarks: each file is its own Google Benchmark program.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vinav_eval vinav_graph vinav_test_support benchmark::benchmark benchmark::benchmark_main)
  add_test(NAME ${name} COMMAND ${name} --benchmark_counters_tabular=true)
  set_tests_properties(${name} PROPERTIES LABELS bench TIMEOUT 3600)
endforeach()
endif()

# vinav: RGB-D + IMU indoor localisation (Gao et al., Sensors 2019) — top-level build.
cmake_minimum_required(VERSION 3.18)
project(vinav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(VINAV_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(VINAV_BUILD_TESTS "Build the GoogleTest suites, accuracy runs and benchmarks" ON)
set(VINAV_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the real data sets (only accuracy runs and benchmarks read it)")

if(VINAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Unity builds: each target's sources compiled in batches of 8, so Eigen, OpenCV, Ceres and gtest headers are
# parsed once per batch instead of once per file (sensors + frontend + their tests from cold: 100 s of CPU instead
# of 174 s). -DVINAV_UNITY_BUILD=OFF compiles file by file (faster incremental rebuilds of one file).
option(VINAV_UNITY_BUILD "compile each target's sources in batches" ON)
set(CMAKE_UNITY_BUILD ${VINAV_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)

# ccache when installed (the Makefile installs it): rebuilds after a branch switch or a clean take seconds.
find_program(VINAV_CCACHE ccache)
if(VINAV_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${VINAV_CCACHE})
endif()

# find_package with a message that names the Debian package to install.
macro(vinav_require cmake_name debian_package)
  find_package(${cmake_name} ${ARGN} QUIET)
  if(NOT ${cmake_name}_FOUND)
    message(FATAL_ERROR "vinav needs ${cmake_name}: install the Debian package '${debian_package}' "
                        "(all packages: config/debian-packages.txt, or simply run `make test`).")
  endif()
endmacro()

vinav_require(Eigen3 libeigen3-dev 3.3 NO_MODULE)
vinav_require(OpenCV "libopencv-dev libopencv-contrib-dev"
              COMPONENTS core imgproc imgcodecs features2d calib3d rgbd)
# Debian 12 builds no xfeatures2d (non-free); cv::SIFT lives in features2d since OpenCV 4.4.
vinav_require(Ceres libceres-dev)
vinav_require(yaml-cpp libyaml-cpp-dev)
vinav_require(CLI11 libcli11-dev)
vinav_require(fmt libfmt-dev)
vinav_require(nlohmann_json nlohmann-json3-dev)
vinav_require(TBB libtbb-dev)
find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "vinav needs pkg-config to find libfreenect: install the Debian package 'pkg-config'.")
endif()
pkg_check_modules(FREENECT QUIET IMPORTED_TARGET libfreenect)
if(NOT FREENECT_FOUND)
  message(FATAL_ERROR "vinav needs libfreenect (found through pkg-config): install the Debian package 'libfreenect-dev'.")
endif()

# One static library per part folder: sources are <folder>/src/*.cpp, headers <folder>/include/vinav/<folder>/.
# A target sees only the include roots of what it links, so including a header of a part it does not depend on
# fails to compile: the one-way dependencies of DESIGN.md are checked by the build.
function(vinav_library name folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${folder}/src/*.cpp)
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/${folder}/include)
endfunction()

add_subdirectory(sensors)
add_subdirectory(frontend)
add_subdirectory(estimation)
add_subdirectory(eval)

if(VINAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

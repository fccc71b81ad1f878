cmake_minimum_required(VERSION 3.25)
project(radcal VERSION 0.1.0 LANGUAGES CXX)

# radcal: target-free radar-to-camera extrinsic calibration (see README.md).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RADCAL_WERROR "Treat compiler warnings as errors (on in CI presets)" OFF)
option(RADCAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RADCAL_BUILD_TESTS "Build the test suite" ON)
option(RADCAL_BUILD_BENCH "Build the benchmarks" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RadcalCompileOptions)
include(RadcalFuzz)

# Every dependency comes from a Debian 12 package (scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
if(RADCAL_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
include(RadcalPrecompiledHeaders)

add_subdirectory(lib)
add_subdirectory(drivers)
add_subdirectory(tools)
add_subdirectory(daemon)

# Test and benchmark support that the product does not ship (synthetic image rendering).
if(RADCAL_BUILD_TESTS OR RADCAL_BUILD_BENCH)
  add_subdirectory(tests/support/render)
endif()

if(RADCAL_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(RADCAL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

radcal_use_precompiled_headers()

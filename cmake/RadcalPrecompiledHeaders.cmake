# Precompiled headers: the third-party headers that nearly every translation unit parses (Eigen,
# GoogleTest, the standard library) are parsed once per build instead of once per file. Measured
# on a loaded 2-core machine: the test objects' compile times a fifth lower, the libraries' a
# twentieth (their time goes to template instantiation, the Ceres Jets above all); the CPU time of
# a whole cold build only a few per cent lower. RADCAL_PCH=OFF switches it off in one place.
#
# One precompiled header serves all the libraries and one all the test executables (REUSE_FROM):
# most targets have one to five files, so a header per target would cost as much as it saves.
# GCC uses a precompiled header only where the macros it depends on are defined the same way, and
# parses the headers as usual otherwise (never a wrong build, at worst no gain): the headers in it
# are chosen to depend on no macro that a radcal target or its dependencies define differently
# (spdlog, glog and OpenCV, whose targets carry such definitions, stay out).
option(RADCAL_PCH "Use precompiled headers for the third-party headers" ON)

# radcal_use_precompiled_headers(): every library and executable defined so far under the source
# tree compiles with one of the two headers, the tests' where it links GoogleTest, the libraries'
# elsewhere; called once at the end of the top-level CMakeLists.txt, so that no new target is
# forgotten.
# The fuzz targets keep their own flags (-fsanitize=fuzzer) and no precompiled header; the clang
# `fuzz` preset turns RADCAL_PCH off, since clang refuses, rather than ignores, a header built
# with other macros.
if(NOT RADCAL_PCH)
  function(radcal_use_precompiled_headers)
  endfunction()
  return()
endif()

set(radcal_pch_dir ${CMAKE_CURRENT_LIST_DIR}/pch)

# With a precompiled header GCC 12 no longer treats the libstdc++ code inlined into a file as a
# system header's, and its middle-end string warnings then report their known false positives
# inside std::string (GCC PR 105651: -Warray-bounds, -Wstringop-overflow, -Wstringop-overread,
# -Wrestrict), which it does not without one. Out-of-bounds accesses stay checked at run time by
# the asan build.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(radcal_compile_options INTERFACE -Wno-array-bounds -Wno-stringop-overflow
                                                          -Wno-stringop-overread -Wno-restrict)
endif()

add_library(radcal_library_pch STATIC ${radcal_pch_dir}/pch_anchor.cpp)
target_link_libraries(radcal_library_pch PRIVATE Eigen3::Eigen radcal_compile_options)
target_precompile_headers(radcal_library_pch PRIVATE ${radcal_pch_dir}/library_pch.hpp)

# The test executables' header needs GoogleTest, which only a build with tests looks for.
if(RADCAL_BUILD_TESTS)
  add_library(radcal_test_pch STATIC ${radcal_pch_dir}/pch_anchor.cpp)
  target_link_libraries(radcal_test_pch PRIVATE Eigen3::Eigen GTest::gtest GTest::gmock
                                                radcal_compile_options)
  target_precompile_headers(radcal_test_pch PRIVATE ${radcal_pch_dir}/test_pch.hpp)
endif()

function(radcal_targets_under directory out)
  get_property(targets DIRECTORY ${directory} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(children DIRECTORY ${directory} PROPERTY SUBDIRECTORIES)
  foreach(child IN LISTS children)
    radcal_targets_under(${child} child_targets)
    list(APPEND targets ${child_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(radcal_use_precompiled_headers)
  radcal_targets_under(${PROJECT_SOURCE_DIR} targets)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(NOT type MATCHES "^(STATIC_LIBRARY|EXECUTABLE)$" OR target MATCHES "_pch$|_fuzz$")
      continue()
    endif()
    get_target_property(libraries ${target} LINK_LIBRARIES)
    if(RADCAL_BUILD_TESTS AND "GTest::gtest" IN_LIST libraries)
      target_precompile_headers(${target} REUSE_FROM radcal_test_pch)
    else()
      target_precompile_headers(${target} REUSE_FROM radcal_library_pch)
    endif()
  endforeach()
endfunction()

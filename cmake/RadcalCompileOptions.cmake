# Compile options shared by every radcal target, applied through the
# radcal_compile_options interface library so that third-party code is untouched.
add_library(radcal_compile_options INTERFACE)
target_compile_options(radcal_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2
  -Wimplicit-fallthrough)
# Every target is compiled as threaded code (-pthread defines _REENTRANT): several dependencies
# (LCM, GLib through OpenCV) bring the flag to some targets, and one set of macros everywhere lets
# the precompiled headers (RadcalPrecompiledHeaders.cmake) serve every target.
target_compile_options(radcal_compile_options INTERFACE -pthread)
target_link_options(radcal_compile_options INTERFACE -pthread)
if(RADCAL_WERROR)
  target_compile_options(radcal_compile_options INTERFACE -Werror)
endif()
if(RADCAL_SANITIZE)
  set(radcal_sanitizers -fsanitize=address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's null, alignment and object-size checks triple the compile time of the Ceres/Jet
    # translation units (batch_calibrator.cpp: 178 s -> 74 s without them), which alone would put
    # CI over its budget. ASan still traps null and out-of-object accesses; the clang `fuzz`
    # preset keeps the whole of -fsanitize=undefined on every parser.
    list(APPEND radcal_sanitizers -fno-sanitize=null,alignment,object-size)
    # The asan preset builds at -O1 (a quarter less compile time on the Ceres/Jet units than -O2),
    # where GCC 12 reports -Wmaybe-uninitialized inside Eigen's fixed-size expressions (through
    # SE3::Inverse) that -O2 and the release build do not; the release build keeps the warning.
    list(APPEND radcal_sanitizers -Wno-maybe-uninitialized)
  endif()
  target_compile_options(radcal_compile_options INTERFACE ${radcal_sanitizers})
  target_link_options(radcal_compile_options INTERFACE -fsanitize=address,undefined)
endif()

# The folder of the real captures (RADCAL_TEST_DATA_DIR, RADCAL_TEST_DATA_FOUND), which every
# test executable is given and the fuzz seed runs use.
include(RadcalTestData)

# radcal_add_test(<name> [RUN_SERIAL] SOURCES <files...> LIBS <targets...>)
# One GoogleTest executable per module; cases are discovered so ctest shows each. Tests read the
# real captures through tests/support/test_data.hpp. RUN_SERIAL: its cases run alone, for tests
# that hold a process or a thread to a real-time bound (a pseudo-terminal at line rate, a stop
# within 2 s), so that the load of parallel tests is not what they measure.
function(radcal_add_test name)
  cmake_parse_arguments(ARG "RUN_SERIAL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main
                                        radcal_compile_options)
  target_compile_definitions(${name} PRIVATE
    RADCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RADCAL_TEST_DATA_DIR="${RADCAL_TEST_DATA_DIR}")
  set(properties TIMEOUT 300)
  if(ARG_RUN_SERIAL)
    list(APPEND properties RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

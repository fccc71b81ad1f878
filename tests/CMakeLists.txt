# The numeric modules' tests (RADCAL_MATH_TESTS): geometry, splines, the simulator, the calibration,
# rendering, fiducials and visual odometry. The asan preset leaves them out to keep CI within its
# budget: they check numbers on fixed-size Eigen math over long sequences, which take minutes to
# compile and to run under the sanitizers, while the code they cover also runs under the
# sanitizers through the command-line, end-to-end and daemon tests (radcal calibrate,
# camera-poses, simulate, every replay).
option(RADCAL_MATH_TESTS "Build the tests of the numeric modules" ON)

add_subdirectory(core)
if(RADCAL_MATH_TESTS)
  add_subdirectory(geometry)
  add_subdirectory(spline)
  add_subdirectory(sim)
endif()
add_subdirectory(io)
add_subdirectory(platform)
add_subdirectory(ti_mmwave)
add_subdirectory(can)
add_subdirectory(serial)
add_subdirectory(radar)
add_subdirectory(rosbag)
add_subdirectory(replay)
add_subdirectory(sources)
if(RADCAL_MATH_TESTS)
  add_subdirectory(calib)
  add_subdirectory(render)
  add_subdirectory(fiducial)
  add_subdirectory(vo)
endif()
add_subdirectory(camera)
add_subdirectory(online)
add_subdirectory(state)
add_subdirectory(camera_capture)
add_subdirectory(lcm_pose)
add_subdirectory(cli)
add_subdirectory(e2e)
add_subdirectory(daemon)

# CI fails on unformatted code: the format check is part of the test suite.
find_program(CLANG_FORMAT_EXECUTABLE clang-format REQUIRED)
add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh ${CLANG_FORMAT_EXECUTABLE})

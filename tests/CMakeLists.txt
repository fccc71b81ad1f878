add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(spline)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(cli)

# CI fails on unformatted code: the format check is part of the test suite.
find_program(CLANG_FORMAT_EXECUTABLE clang-format REQUIRED)
add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh ${CLANG_FORMAT_EXECUTABLE})

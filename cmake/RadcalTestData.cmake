# Where the real sensor captures are (TI UART streams, a host-timestamped chunk container, a ROS
# bag, ...). They stay outside the repository, as OpenCV keeps its test data in opencv_extra: the
# source tree stays small and a fresh clone builds and passes its tests without them.
#
#   RADCAL_TEST_DATA          the data folder, the one place it is named. Default: the environment
#                             variable RADCAL_TEST_DATA at the first configure, else ../shared/data
#                             beside the source tree. A relative path is taken from the source tree
#                             (one given with -D from the working directory, as CMake does).
#   RADCAL_REQUIRE_TEST_DATA  ON: a missing folder is a configure error, so that a CI run never
#                             silently stops running the tests on real captures. OFF (default):
#                             those tests skip, naming RADCAL_TEST_DATA.
#
# Sets RADCAL_TEST_DATA_DIR (absolute, normalised) and RADCAL_TEST_DATA_FOUND.
#
# Nothing is built from the captures, and no build rule depends on them. Test executables get the
# folder as RADCAL_TEST_DATA_DIR (read through tests/support/test_data.hpp) and look at run time.
# ctest entries that take capture paths as arguments (fuzz seed runs) exist only when the folder
# existed at configure time: re-run cmake after adding it.
if(DEFINED ENV{RADCAL_TEST_DATA} AND NOT "$ENV{RADCAL_TEST_DATA}" STREQUAL "")
  set(radcal_test_data_default "$ENV{RADCAL_TEST_DATA}")
else()
  cmake_path(SET radcal_test_data_default NORMALIZE "${PROJECT_SOURCE_DIR}/../shared/data")
endif()
set(RADCAL_TEST_DATA "${radcal_test_data_default}" CACHE PATH
    "Folder of the real sensor captures the tests read (default: environment RADCAL_TEST_DATA, else ../shared/data beside the source tree)")
option(RADCAL_REQUIRE_TEST_DATA "Fail at configure time when the RADCAL_TEST_DATA folder is missing" OFF)

function(radcal_absolute_folder path out)
  cmake_path(ABSOLUTE_PATH path BASE_DIRECTORY "${PROJECT_SOURCE_DIR}" NORMALIZE)
  string(REGEX REPLACE "(.)/$" "\\1" path "${path}")
  set(${out} "${path}" PARENT_SCOPE)
endfunction()
radcal_absolute_folder("${RADCAL_TEST_DATA}" RADCAL_TEST_DATA_DIR)

# The environment is read once, when the cache entry is made; say so when it has changed since.
if(DEFINED ENV{RADCAL_TEST_DATA} AND NOT "$ENV{RADCAL_TEST_DATA}" STREQUAL "")
  radcal_absolute_folder("$ENV{RADCAL_TEST_DATA}" radcal_test_data_env)
  if(NOT radcal_test_data_env STREQUAL RADCAL_TEST_DATA_DIR)
    message(WARNING "The environment variable RADCAL_TEST_DATA is '$ENV{RADCAL_TEST_DATA}', but this "
                    "build folder keeps RADCAL_TEST_DATA='${RADCAL_TEST_DATA}' in its cache: pass "
                    "-DRADCAL_TEST_DATA=<folder> to change it.")
  endif()
endif()

if(IS_DIRECTORY "${RADCAL_TEST_DATA_DIR}")
  set(RADCAL_TEST_DATA_FOUND TRUE)
  message(STATUS "radcal test data: ${RADCAL_TEST_DATA_DIR}")
elseif(RADCAL_REQUIRE_TEST_DATA)
  message(FATAL_ERROR "RADCAL_REQUIRE_TEST_DATA is ON but the test data folder "
                      "'${RADCAL_TEST_DATA_DIR}' does not exist: set RADCAL_TEST_DATA (CMake cache "
                      "variable, or the environment variable at the first configure) to the folder "
                      "of the real captures.")
else()
  set(RADCAL_TEST_DATA_FOUND FALSE)
  message(STATUS "radcal test data: '${RADCAL_TEST_DATA_DIR}' not found; the tests on real captures "
                 "will skip (set RADCAL_TEST_DATA to the folder of the captures)")
endif()

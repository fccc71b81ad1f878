// The real sensor captures (TI UART streams, a host-timestamped chunk container, a ROS bag, ...),
// found in one place. They live outside the repository, in the folder the CMake cache variable
// RADCAL_TEST_DATA names (cmake/RadcalTestData.cmake), so a fresh clone builds and tests without
// them: a test that reads a capture starts with RADCAL_SKIP_WITHOUT_TEST_DATA() and is skipped,
// with one message that names RADCAL_TEST_DATA, when the folder is absent. A folder that is there
// but lacks a file is a failure, not a skip: the captures and the tests that know their facts
// belong together.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace radcal::testing {

/// The data folder this build was configured with (absolute).
inline std::filesystem::path TestDataDir() {
  return std::filesystem::path(RADCAL_TEST_DATA_DIR);
}

/// True when the data folder exists.
inline bool HasTestData() {
  std::error_code error;
  return std::filesystem::is_directory(TestDataDir(), error);
}

/// A file in the data folder, e.g. TestDataPath("ti-uart/xwr68xx_sdk3.3_oob_stream.dat").
inline std::filesystem::path TestDataPath(std::string_view relative) {
  return TestDataDir() / relative;
}

/// Why a test on real captures did not run, and how to make it run.
inline std::string MissingTestDataMessage() {
  return "real captures not found: " + TestDataDir().string() +
         " does not exist; set the CMake cache variable RADCAL_TEST_DATA (or the environment "
         "variable RADCAL_TEST_DATA before the first configure) to the folder of the captures";
}

}  // namespace radcal::testing

/// Skips the current test (from a TEST body or a fixture's SetUp) when the data folder is absent.
#define RADCAL_SKIP_WITHOUT_TEST_DATA()                            \
  do {                                                             \
    if (!::radcal::testing::HasTestData()) {                       \
      GTEST_SKIP() << ::radcal::testing::MissingTestDataMessage(); \
    }                                                              \
  } while (false)

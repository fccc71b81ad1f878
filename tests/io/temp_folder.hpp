// Test helpers of the io suite: the shared TempFolder and whole-file reads and writes.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <system_error>

#include "../support/temp_folder.hpp"
#include "../support/whole_files.hpp"

namespace radcal::io::testing {

using radcal::testing::ReadWholeFile;
using radcal::testing::TempFolder;
using radcal::testing::WriteWholeFile;

}  // namespace radcal::io::testing

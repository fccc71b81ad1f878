// Runs the real `radcal` executable for the end-to-end CLI tests.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace radcal::testing_support {

inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// Runs `radcal <args>` with stdout/stderr captured into `output`; returns the exit code.
inline int RunRadcal(const std::string& args, std::string* output = nullptr) {
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() / ("radcal_cli_test_" + std::to_string(getpid()));
  const std::string command =
      std::string(RADCAL_CLI_PATH) + " " + args + " >" + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  if (output != nullptr) *output = ReadAll(log);
  std::filesystem::remove(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace radcal::testing_support

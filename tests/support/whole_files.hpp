// Whole-file reads and writes for tests that check what a module wrote or feed it a file.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace radcal::testing {

inline std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string contents(std::filesystem::file_size(path), '\0');
  in.read(contents.data(), static_cast<std::streamsize>(contents.size()));
  return contents;
}

inline void WriteWholeFile(const std::filesystem::path& path, const std::string& contents) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << contents;
}

}  // namespace radcal::testing

#include "radcal/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "temp_folder.hpp"

namespace radcal::io {
namespace {

using testing::ReadWholeFile;
using testing::TempFolder;
using testing::WriteWholeFile;

TEST(WriteFileAtomically, CreatesTheFileAndLeavesNoTemporaryBehind) {
  TempFolder folder;
  const auto path = folder.path() / "result.json";
  ASSERT_TRUE(WriteFileAtomically(path, std::string_view("{\"ok\": true}\n")).ok());
  EXPECT_EQ(ReadWholeFile(path), "{\"ok\": true}\n");
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"result.json"}));
}

TEST(WriteFileAtomically, ReplacesAnExistingFileByRenameNotInPlace) {
  TempFolder folder;
  const auto path = folder.path() / "poses.txt";
  const auto other_name = folder.path() / "old_link";
  WriteWholeFile(path, "old contents that are longer than the new ones\n");
  // A second name for the old inode. An in-place rewrite would change what it shows; an atomic
  // replacement puts a new inode under `path` and leaves the old one intact.
  std::filesystem::create_hard_link(path, other_name);
  struct stat before {};
  ASSERT_EQ(::stat(path.c_str(), &before), 0);

  ASSERT_TRUE(WriteFileAtomically(path, std::string_view("new\n")).ok());

  EXPECT_EQ(ReadWholeFile(path), "new\n");
  EXPECT_EQ(ReadWholeFile(other_name), "old contents that are longer than the new ones\n");
  struct stat after {};
  ASSERT_EQ(::stat(path.c_str(), &after), 0);
  EXPECT_NE(before.st_ino, after.st_ino);
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"poses.txt", "old_link"}));
}

TEST(WriteFileAtomically, WritesEmptyAndBinaryContents) {
  TempFolder folder;
  ASSERT_TRUE(WriteFileAtomically(folder.path() / "empty", std::string_view()).ok());
  EXPECT_EQ(std::filesystem::file_size(folder.path() / "empty"), 0u);

  std::vector<std::uint8_t> bytes;
  for (int round = 0; round < 3; ++round) {
    for (int b = 0; b < 256; ++b) bytes.push_back(static_cast<std::uint8_t>(b));
  }
  ASSERT_TRUE(WriteFileAtomically(folder.path() / "bytes.bin", bytes).ok());
  const std::string read = ReadWholeFile(folder.path() / "bytes.bin");
  ASSERT_EQ(read.size(), bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    ASSERT_EQ(static_cast<std::uint8_t>(read[i]), bytes[i]) << "byte " << i;
  }
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"empty", "bytes.bin"}));
}

TEST(WriteFileAtomically, MissingFolderIsNotFound) {
  TempFolder folder;
  const auto path = folder.path() / "no_such_folder" / "out.txt";
  const Status status = WriteFileAtomically(path, std::string_view("x"));
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(status.error().message,
            path.string() + ": create temporary file: No such file or directory");
}

TEST(WriteFileAtomically, FailedRenameRemovesTheTemporaryAndKeepsTheDestination) {
  TempFolder folder;
  // A non-empty folder cannot be replaced by a file: rename(2) fails after the data is written.
  const auto path = folder.path() / "occupied";
  std::filesystem::create_directory(path);
  WriteWholeFile(path / "inside.txt", "keep");
  const Status status = WriteFileAtomically(path, std::string_view("data"));
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kIoError);
  EXPECT_NE(status.error().message.find(path.string() + ": rename temporary file over it: "),
            std::string::npos)
      << status.error().message;
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"occupied"}));
  EXPECT_EQ(ReadWholeFile(path / "inside.txt"), "keep");
}

TEST(WriteFileAtomically, RepeatedWritesLeaveOnlyTheLastVersion) {
  TempFolder folder;
  const auto path = folder.path() / "state.txt";
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(WriteFileAtomically(path, std::to_string(i)).ok());
  }
  EXPECT_EQ(ReadWholeFile(path), "49");
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"state.txt"}));
}

/// The id of a process that has exited and been reaped, so that no process has it (until the
/// system reuses it, which takes the whole pid range).
pid_t ExitedProcessId() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(RemoveStaleTemporaryFiles, RemovesOnlyTheTemporariesOfDeadWritersOfThatFile) {
  TempFolder folder;
  const auto path = folder.path() / "active.json";
  WriteWholeFile(path, "current");
  const std::string dead = std::to_string(ExitedProcessId());
  const std::string alive = std::to_string(::getpid());
  WriteWholeFile(folder.path() / (".active.json.tmp." + dead + ".0.123"), "torn");
  WriteWholeFile(folder.path() / (".active.json.tmp." + dead + ".7.9"), "torn");
  // A write in progress in a living process, another file's temporary and look-alikes stay.
  WriteWholeFile(folder.path() / (".active.json.tmp." + alive + ".1.5"), "in progress");
  WriteWholeFile(folder.path() / (".other.json.tmp." + dead + ".0.1"), "other");
  WriteWholeFile(folder.path() / ".active.json.tmp.notapid.0.1", "x");
  WriteWholeFile(folder.path() / (".active.json.tmp." + dead), "x");

  const Result<std::size_t> removed = RemoveStaleTemporaryFiles(path);
  ASSERT_TRUE(removed.ok()) << removed.error().ToString();
  EXPECT_EQ(*removed, 2u);
  EXPECT_EQ(folder.Entries(),
            (std::set<std::string>{"active.json", ".active.json.tmp." + alive + ".1.5",
                                   ".other.json.tmp." + dead + ".0.1",
                                   ".active.json.tmp.notapid.0.1", ".active.json.tmp." + dead}));
  EXPECT_EQ(ReadWholeFile(path), "current");
}

TEST(RemoveStaleTemporaryFiles, MissingFolderIsNotFound) {
  TempFolder folder;
  const Result<std::size_t> removed =
      RemoveStaleTemporaryFiles(folder.path() / "no_such_folder" / "active.json");
  ASSERT_FALSE(removed.ok());
  EXPECT_EQ(removed.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace radcal::io

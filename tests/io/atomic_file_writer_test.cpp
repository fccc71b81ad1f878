#include "radcal/io/atomic_file_writer.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "radcal/io/atomic_file.hpp"
#include "temp_folder.hpp"

namespace radcal::io {
namespace {

using testing::ReadWholeFile;
using testing::TempFolder;
using testing::WriteWholeFile;

TEST(AtomicFileWriter, PiecesAppearTogetherOnlyAtCommit) {
  TempFolder folder;
  const auto path = folder.path() / "radar.csv";
  WriteWholeFile(path, "old\n");
  Result<AtomicFileWriter> writer = AtomicFileWriter::Create(path);
  ASSERT_TRUE(writer.ok()) << writer.error().ToString();
  ASSERT_TRUE(writer->Append(std::string_view("header\n")).ok());
  const std::vector<std::uint8_t> bytes = {0x00, 0xff, 0x0a};
  ASSERT_TRUE(writer->Append(bytes).ok());
  ASSERT_TRUE(writer->Append(std::string_view()).ok());
  ASSERT_TRUE(writer->Append(std::string_view("tail")).ok());
  EXPECT_EQ(writer->size(), 14u);
  // Until the commit the destination keeps its old contents, and the pieces sit in one temporary.
  EXPECT_EQ(ReadWholeFile(path), "old\n");
  EXPECT_EQ(folder.Entries().size(), 2u);

  ASSERT_TRUE(writer->Commit().ok());
  EXPECT_EQ(ReadWholeFile(path), std::string("header\n\x00\xff\ntail", 14));
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"radar.csv"}));
}

TEST(AtomicFileWriter, GivesTheBytesOfWriteFileAtomically) {
  TempFolder folder;
  std::string whole;
  Result<AtomicFileWriter> writer = AtomicFileWriter::Create(folder.path() / "pieces.txt");
  ASSERT_TRUE(writer.ok());
  for (int i = 0; i < 1000; ++i) {
    const std::string line = std::to_string(i * 7919) + "\n";
    whole += line;
    ASSERT_TRUE(writer->Append(line).ok());
  }
  ASSERT_TRUE(writer->Commit().ok());
  ASSERT_TRUE(WriteFileAtomically(folder.path() / "whole.txt", whole).ok());
  EXPECT_EQ(ReadWholeFile(folder.path() / "pieces.txt"),
            ReadWholeFile(folder.path() / "whole.txt"));
}

TEST(AtomicFileWriter, WithoutCommitTheTemporaryGoesAndTheDestinationStays) {
  TempFolder folder;
  const auto path = folder.path() / "truth.json";
  WriteWholeFile(path, "previous");
  {
    Result<AtomicFileWriter> writer = AtomicFileWriter::Create(path);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->Append(std::string_view("partial")).ok());
  }
  EXPECT_EQ(ReadWholeFile(path), "previous");
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"truth.json"}));

  // A moved writer owns the temporary; the moved-from one removes nothing when it goes.
  Result<AtomicFileWriter> first = AtomicFileWriter::Create(folder.path() / "a.txt");
  ASSERT_TRUE(first.ok());
  AtomicFileWriter moved = std::move(*first);
  ASSERT_TRUE(moved.Append(std::string_view("a")).ok());
  ASSERT_TRUE(moved.Commit().ok());
  EXPECT_EQ(ReadWholeFile(folder.path() / "a.txt"), "a");
}

TEST(AtomicFileWriter, AfterCommitEveryCallFails) {
  TempFolder folder;
  Result<AtomicFileWriter> writer = AtomicFileWriter::Create(folder.path() / "once.txt");
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer->Commit().ok());
  EXPECT_EQ(ReadWholeFile(folder.path() / "once.txt"), "");
  const Status append = writer->Append(std::string_view("late"));
  ASSERT_FALSE(append.ok());
  EXPECT_EQ(append.error().code, ErrorCode::kFailedPrecondition);
  const Status again = writer->Commit();
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_EQ(ReadWholeFile(folder.path() / "once.txt"), "");
}

TEST(AtomicFileWriter, MissingFolderIsNotFound) {
  TempFolder folder;
  const auto path = folder.path() / "no_such_folder" / "out.txt";
  const Result<AtomicFileWriter> writer = AtomicFileWriter::Create(path);
  ASSERT_FALSE(writer.ok());
  EXPECT_EQ(writer.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(writer.error().message,
            path.string() + ": create temporary file: No such file or directory");
  const Result<AtomicFileWriter> no_name = AtomicFileWriter::Create(folder.path() / "");
  ASSERT_FALSE(no_name.ok());
  EXPECT_EQ(no_name.error().code, ErrorCode::kInvalidArgument);
}

TEST(AtomicFileWriter, FailedRenameRemovesTheTemporaryAndKeepsTheDestination) {
  TempFolder folder;
  // A non-empty folder cannot be replaced by a file: rename(2) fails after the data is written.
  const auto path = folder.path() / "occupied";
  std::filesystem::create_directory(path);
  WriteWholeFile(path / "inside.txt", "keep");
  Result<AtomicFileWriter> writer = AtomicFileWriter::Create(path);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE(writer->Append(std::string_view("data")).ok());
  const Status status = writer->Commit();
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kIoError);
  EXPECT_NE(status.error().message.find(path.string() + ": rename temporary file over it: "),
            std::string::npos)
      << status.error().message;
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"occupied"}));
  EXPECT_EQ(ReadWholeFile(path / "inside.txt"), "keep");
  EXPECT_EQ(writer->Append(std::string_view("more")).error().code, ErrorCode::kFailedPrecondition);
}

}  // namespace
}  // namespace radcal::io

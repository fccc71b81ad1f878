#include "radcal/io/byte_capture.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "radcal/io/chunked_byte_reader.hpp"
#include "temp_folder.hpp"

namespace radcal::io {
namespace {

using testing::TempFolder;

std::vector<std::uint8_t> RandomBytes(std::size_t count) {
  std::mt19937 random(7);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> bytes(count);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(byte(random));
  return bytes;
}

TEST(ByteCapture, WriteThenReadGivesTheSameBytes) {
  TempFolder folder;
  const auto path = folder.path() / "uart.bin";
  const std::vector<std::uint8_t> bytes = RandomBytes(200'003);  // more than one 64 KiB block
  ASSERT_TRUE(WriteByteCapture(path, bytes).ok());
  const Result<std::vector<std::uint8_t>> read = ReadByteCapture(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(*read, bytes);
  EXPECT_EQ(folder.Entries(), (std::set<std::string>{"uart.bin"}));
}

TEST(ByteCapture, ReadsEmptyFilesAndStreams) {
  TempFolder folder;
  ASSERT_TRUE(WriteByteCapture(folder.path() / "empty.bin", {}).ok());
  const Result<std::vector<std::uint8_t>> read = ReadByteCapture(folder.path() / "empty.bin");
  ASSERT_TRUE(read.ok());
  EXPECT_TRUE(read->empty());

  std::istringstream stream(std::string("\x00\xff\x0a\x0d", 4));
  const Result<std::vector<std::uint8_t>> from_stream = ReadByteCapture(stream, "memory");
  ASSERT_TRUE(from_stream.ok());
  EXPECT_EQ(*from_stream, (std::vector<std::uint8_t>{0x00, 0xFF, 0x0A, 0x0D}));
}

TEST(ByteCapture, MissingFileIsNotFound) {
  TempFolder folder;
  const auto path = folder.path() / "missing.bin";
  const Result<std::vector<std::uint8_t>> read = ReadByteCapture(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(read.error().message, path.string() + ": no such file");
  const Result<ChunkedByteReader> reader = ChunkedByteReader::Open(path, 16);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.error().code, ErrorCode::kNotFound);
}

TEST(ChunkedByteReader, CutsTheCaptureIntoFixedChunksAndEndsWithEmpty) {
  TempFolder folder;
  const auto path = folder.path() / "capture.bin";
  const std::vector<std::uint8_t> bytes = RandomBytes(10'000);
  ASSERT_TRUE(WriteByteCapture(path, bytes).ok());
  for (const std::size_t chunk_size : {std::size_t{1}, std::size_t{7}, std::size_t{64},
                                       std::size_t{10'000}, std::size_t{20'000}}) {
    Result<ChunkedByteReader> reader = ChunkedByteReader::Open(path, chunk_size);
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    EXPECT_EQ(reader->chunk_size(), chunk_size);
    std::vector<std::uint8_t> joined;
    std::size_t chunks = 0;
    while (true) {
      const Result<std::span<const std::uint8_t>> chunk = reader->Next();
      ASSERT_TRUE(chunk.ok()) << chunk.error().message;
      if (chunk->empty()) break;
      const bool is_last = joined.size() + chunk->size() == bytes.size();
      if (!is_last) {
        ASSERT_EQ(chunk->size(), chunk_size) << "chunk " << chunks;
      }
      EXPECT_LE(chunk->size(), chunk_size);
      joined.insert(joined.end(), chunk->begin(), chunk->end());
      ++chunks;
      EXPECT_EQ(reader->offset(), joined.size());
    }
    EXPECT_EQ(joined, bytes) << "chunk size " << chunk_size;
    EXPECT_EQ(chunks, (bytes.size() + chunk_size - 1) / chunk_size);
    // The end stays the end.
    const Result<std::span<const std::uint8_t>> again = reader->Next();
    ASSERT_TRUE(again.ok());
    EXPECT_TRUE(again->empty());
    EXPECT_EQ(reader->offset(), bytes.size());
  }
}

TEST(ChunkedByteReader, ReadsFromAStream) {
  std::istringstream stream("abcdefghij");
  ChunkedByteReader reader(stream, "memory", 4);
  std::vector<std::string> chunks;
  while (true) {
    const Result<std::span<const std::uint8_t>> chunk = reader.Next();
    ASSERT_TRUE(chunk.ok());
    if (chunk->empty()) break;
    chunks.emplace_back(chunk->begin(), chunk->end());
  }
  EXPECT_EQ(chunks, (std::vector<std::string>{"abcd", "efgh", "ij"}));
}

}  // namespace
}  // namespace radcal::io

// Streaming a bag from a file: several chunks of every compression, read in order chunk by
// chunk with memory bounded by about one chunk; a bag cut in the middle or damaged inside
// delivers what came before the damage, then says where it is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "../support/temp_folder.hpp"
#include "bag_writer.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/bag_message_reader.hpp"
#include "radcal/rosbag/radar_scan_reader.hpp"
#include "read_messages.hpp"
#include "ros_serializer.hpp"
#include "test_bags.hpp"

namespace radcal::rosbag {
namespace {

constexpr std::int64_t kNsPerSec = 1'000'000'000;

// Receive time of message k in ns after kBaseSec: 10 ms apart with a jitter of up to +-8 ms, so
// that neighbouring messages, and chunks at their boundaries, are out of time order; every 17th
// message shares the time of the one before it.
std::int64_t JitteredNs(int k) {
  if (k > 0 && k % 17 == 0) return JitteredNs(k - 1);
  return 100'000'000 + std::int64_t{k} * 10'000'000 + std::int64_t{(k * 7) % 5 - 2} * 4'000'000;
}

// Messages of the three test connections; radar clouds carry `points_per_cloud` points.
std::vector<testing::TestMessage> LongRecording(int count, int points_per_cloud) {
  std::vector<testing::TestMessage> messages;
  for (int k = 0; k < count; ++k) {
    testing::TestMessage m;
    m.conn = static_cast<std::uint32_t>(k % 3);
    const std::int64_t ns = JitteredNs(k);
    m.sec = testing::kBaseSec + static_cast<std::uint32_t>(ns / kNsPerSec);
    m.nsec = static_cast<std::uint32_t>(ns % kNsPerSec);
    const testing::RosStamp stamp{static_cast<std::uint32_t>(k), m.sec, m.nsec, "world"};
    if (m.conn == 0) {
      m.data = testing::SerializePoseStamped(stamp, testing::TestPosition(k),
                                             testing::TestOrientation(k));
    } else if (m.conn == 1) {
      m.data = testing::SerializeOdometry(stamp, "base_link", testing::TestPosition(k),
                                          testing::TestOrientation(k));
    } else {
      std::vector<testing::RosRadarPoint> points;
      for (int i = 0; i < points_per_cloud; ++i) {
        points.push_back({1.0F + 0.01F * static_cast<float>(i), 0.5F, 0.25F,
                          static_cast<float>(k % 50), 0.1F * static_cast<float>(i - k % 7)});
      }
      m.data = testing::SerializePointCloud2(testing::TiRadarCloud(stamp, points));
    }
    messages.push_back(std::move(m));
  }
  return messages;
}

std::uint32_t LoadU32(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = (value << 8) | bytes[offset + static_cast<std::size_t>(i)];
  return value;
}

std::int64_t ReceiveNs(const testing::TestMessage& m) {
  return std::int64_t{m.sec} * kNsPerSec + m.nsec;
}

// Indices of `messages` in the order of a whole-bag stable sort by receive time.
std::vector<std::size_t> TimeOrder(const std::vector<testing::TestMessage>& messages) {
  std::vector<std::size_t> order(messages.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return ReceiveNs(messages[a]) < ReceiveNs(messages[b]);
  });
  return order;
}

std::filesystem::path WriteFile(const std::filesystem::path& path,
                                const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  EXPECT_TRUE(out.good());
  return path;
}

std::size_t LargestChunk(const Bag& bag) {
  std::size_t largest = 0;
  for (const ChunkSummary& chunk : bag.chunks()) {
    largest = std::max<std::size_t>(largest, chunk.uncompressed_bytes);
  }
  return largest;
}

testing::BagLayout MixedLayout(std::size_t messages_per_chunk) {
  testing::BagLayout layout;
  layout.messages_per_chunk = messages_per_chunk;
  layout.chunk_compressions = {Compression::kNone, Compression::kBz2, Compression::kLz4};
  return layout;
}

TEST(BagStream, ChunksOfEveryCompressionStreamFromAFileInTimeOrder) {
  const std::vector<testing::TestMessage> messages = LongRecording(240, 20);
  const testing::WrittenBag written =
      testing::WriteBag(testing::TestConnections(), messages, MixedLayout(10));
  radcal::testing::TempFolder folder;
  Result<Bag> bag = Bag::Open(WriteFile(folder.path() / "mixed.bag", written.bytes));
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  EXPECT_FALSE(bag->damage());
  ASSERT_EQ(bag->chunks().size(), 24U);
  for (std::size_t i = 0; i < bag->chunks().size(); ++i) {
    EXPECT_EQ(bag->chunks()[i].compression, MixedLayout(10).chunk_compressions[i % 3]);
  }
  EXPECT_EQ(bag->message_count(), messages.size());

  const std::vector<std::size_t> expected = TimeOrder(messages);
  ASSERT_NE(expected, [&] {  // the recording is really out of order across chunks
    std::vector<std::size_t> file_order(messages.size());
    std::iota(file_order.begin(), file_order.end(), 0);
    return file_order;
  }());
  BagMessageReader reader = bag->Read(MessageOrder::kTime);
  const std::size_t largest = LargestChunk(*bag);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    Result<std::optional<BagMessage>> message = reader.Next();
    ASSERT_TRUE(message.ok()) << message.error().ToString();
    ASSERT_TRUE(*message) << "the stream ended after " << i << " messages";
    const testing::TestMessage& e = messages[expected[i]];
    EXPECT_EQ((*message)->connection->id, e.conn) << "position " << i;
    EXPECT_EQ((*message)->receive_time.ns(), ReceiveNs(e)) << "position " << i;
    EXPECT_TRUE(
        std::equal((*message)->data.begin(), (*message)->data.end(), e.data.begin(), e.data.end()))
        << "position " << i << " should hold message " << expected[i];
    EXPECT_EQ((*message)->chunk_offset, written.chunk_offsets[expected[i] / 10]);
    EXPECT_LE(reader.buffered_bytes(), 2 * largest) << "position " << i;
  }
  Result<std::optional<BagMessage>> end = reader.Next();
  ASSERT_TRUE(end.ok()) << end.error().ToString();
  EXPECT_FALSE(*end);
  EXPECT_TRUE(reader.at_end());
  EXPECT_EQ(reader.chunks_read(), 24U);
  EXPECT_EQ(reader.buffered_bytes(), 0U);

  // File order is the order written.
  const std::vector<testing::OwnedMessage> by_file =
      testing::AllMessages(*bag, MessageOrder::kFile);
  ASSERT_EQ(by_file.size(), messages.size());
  for (std::size_t i = 0; i < messages.size(); ++i) {
    EXPECT_EQ(by_file[i].data, messages[i].data) << "message " << i;
  }
}

TEST(BagStream, RadarScansOfOneTopicStreamInTimeOrder) {
  const std::vector<testing::TestMessage> messages = LongRecording(240, 20);
  radcal::testing::TempFolder folder;
  Result<Bag> bag = Bag::Open(
      WriteFile(folder.path() / "mixed.bag",
                testing::WriteBag(testing::TestConnections(), messages, MixedLayout(10)).bytes));
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  Result<RadarScanReader> reader = RadarScanReader::Open(*bag, testing::kRadarTopic);
  ASSERT_TRUE(reader.ok()) << reader.error().ToString();
  std::vector<std::uint32_t> frame_numbers;  // header.seq = k
  while (true) {
    Result<std::optional<RadarFrame>> scan = reader->Next();
    ASSERT_TRUE(scan.ok()) << scan.error().ToString();
    if (!*scan) break;
    EXPECT_EQ((*scan)->points.size(), 20U);
    frame_numbers.push_back((*scan)->frame_number);
  }
  std::vector<std::uint32_t> expected;
  for (const std::size_t k : TimeOrder(messages)) {
    if (messages[k].conn == 2) expected.push_back(static_cast<std::uint32_t>(k));
  }
  EXPECT_EQ(frame_numbers, expected);
}

TEST(BagStream, MemoryStaysAtAboutOneChunkHoweverLongTheBag) {
  // 100 chunks of 30 messages, a third each uncompressed, bz2 and lz4.
  const std::vector<testing::TestMessage> messages = LongRecording(3000, 200);
  radcal::testing::TempFolder folder;
  Result<Bag> bag = Bag::Open(
      WriteFile(folder.path() / "long.bag",
                testing::WriteBag(testing::TestConnections(), messages, MixedLayout(30)).bytes));
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  ASSERT_EQ(bag->chunks().size(), 100U);
  std::size_t total = 0;
  for (const ChunkSummary& chunk : bag->chunks()) total += chunk.uncompressed_bytes;
  const std::size_t largest = LargestChunk(*bag);
  ASSERT_GT(total, 50 * largest);

  for (const MessageOrder order : {MessageOrder::kTime, MessageOrder::kFile}) {
    BagMessageReader reader = bag->Read(order);
    std::size_t count = 0;
    std::size_t most_buffered = 0;
    while (true) {
      Result<std::optional<BagMessage>> message = reader.Next();
      ASSERT_TRUE(message.ok()) << message.error().ToString();
      if (!*message) break;
      ++count;
      most_buffered = std::max(most_buffered, reader.buffered_bytes());
    }
    EXPECT_EQ(count, messages.size());
    EXPECT_GE(most_buffered, largest / 2);  // chunks were held while their messages went out
    EXPECT_LE(most_buffered, 2 * largest);
    if (order == MessageOrder::kFile) {
      EXPECT_LE(most_buffered, largest);  // one chunk at a time
    }
  }
}

TEST(BagStream, ABagCutInTheMiddleDeliversTheScansBeforeTheCut) {
  const std::vector<testing::TestMessage> messages = LongRecording(240, 20);
  for (const bool indexed : {true, false}) {
    SCOPED_TRACE(indexed ? "indexed" : "never closed");
    testing::BagLayout layout = MixedLayout(10);
    layout.write_index = indexed;
    const testing::WrittenBag written =
        testing::WriteBag(testing::TestConnections(), messages, layout);
    // Cut in the middle of chunk 12: chunks 0..11 (messages 0..119) are whole.
    const std::size_t cut = written.chunk_offsets[12] + 200;
    radcal::testing::TempFolder folder;
    Result<Bag> bag = Bag::Open(WriteFile(
        folder.path() / "cut.bag",
        std::vector<std::uint8_t>(written.bytes.begin(),
                                  written.bytes.begin() + static_cast<std::ptrdiff_t>(cut))));
    ASSERT_TRUE(bag.ok()) << bag.error().ToString();
    ASSERT_TRUE(bag->damage());
    EXPECT_EQ(bag->chunks().size(), 12U);

    std::vector<testing::TestMessage> before_cut(messages.begin(), messages.begin() + 120);
    std::vector<std::uint32_t> expected;
    for (const std::size_t k : TimeOrder(before_cut)) {
      if (before_cut[k].conn == 2) expected.push_back(static_cast<std::uint32_t>(k));
    }
    Result<RadarScanReader> reader = RadarScanReader::Open(*bag, testing::kRadarTopic);
    ASSERT_TRUE(reader.ok()) << reader.error().ToString();
    std::vector<std::uint32_t> delivered;
    std::optional<Error> error;
    while (true) {
      Result<std::optional<RadarFrame>> scan = reader->Next();
      if (!scan.ok()) {
        error = scan.error();
        break;
      }
      ASSERT_TRUE(*scan) << "the stream ended without an error";
      delivered.push_back((*scan)->frame_number);
    }
    EXPECT_EQ(delivered, expected);
    ASSERT_TRUE(error);
    EXPECT_EQ(error->code, ErrorCode::kParseError);
    // The cut chunk's data length is where the file ends too early.
    const std::size_t length_at =
        written.chunk_offsets[12] + 4 + LoadU32(written.bytes, written.chunk_offsets[12]);
    EXPECT_NE(
        error->message.find("byte " + std::to_string(length_at) + ": chunk record data length "),
        std::string::npos)
        << error->message;
    if (indexed) {
      EXPECT_NE(error->message.find("the file is truncated"), std::string::npos) << error->message;
    }
    EXPECT_TRUE(reader->at_end());
    Result<std::optional<RadarFrame>> after = reader->Next();
    ASSERT_TRUE(after.ok());
    EXPECT_FALSE(*after);
  }
}

TEST(BagStream, ADamagedChunkInsideAnIndexedBagEndsTheStreamThere) {
  const std::vector<testing::TestMessage> messages = LongRecording(240, 20);
  const testing::WrittenBag written =
      testing::WriteBag(testing::TestConnections(), messages, MixedLayout(10));
  std::vector<std::uint8_t> bytes = written.bytes;
  // Chunk 14 is an lz4 chunk (14 % 3 == 2): flip a byte in the middle of its data.
  const std::size_t chunk = written.chunk_offsets[14];
  bytes[(chunk + written.chunk_offsets[15]) / 2] ^= 0x5A;
  radcal::testing::TempFolder folder;
  Result<Bag> bag = Bag::Open(WriteFile(folder.path() / "damaged.bag", bytes));
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  EXPECT_FALSE(bag->damage());  // the index is whole: the damage is found when reading
  const testing::ReadOutcome read = testing::ReadMessages(*bag, MessageOrder::kTime);
  ASSERT_TRUE(read.error);
  EXPECT_EQ(read.error->message.rfind((folder.path() / "damaged.bag").string() + ": byte " +
                                          std::to_string(chunk) + ": chunk: lz4 data of ",
                                      0),
            0U)
      << read.error->message;
  // What came out is the start of the whole bag's time order: everything due before chunk 14.
  const std::vector<std::size_t> expected = TimeOrder(messages);
  ASSERT_GE(read.messages.size(), 130U);
  ASSERT_LT(read.messages.size(), 150U);
  for (std::size_t i = 0; i < read.messages.size(); ++i) {
    EXPECT_EQ(read.messages[i].data, messages[expected[i]].data) << "position " << i;
  }
}

}  // namespace
}  // namespace radcal::rosbag

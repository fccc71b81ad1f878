#include "radcal/rosbag/bag.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "bag_writer.hpp"
#include "read_messages.hpp"
#include "test_bags.hpp"

namespace radcal::rosbag {
namespace {

using testing::FindBytes;
using testing::TestBag;
using testing::WrittenBag;

constexpr const char* kSource = "test.bag";

std::uint32_t LoadU32(const std::vector<std::uint8_t>& bytes, std::size_t offset) {
  return static_cast<std::uint32_t>(bytes[offset]) |
         (static_cast<std::uint32_t>(bytes[offset + 1]) << 8) |
         (static_cast<std::uint32_t>(bytes[offset + 2]) << 16) |
         (static_cast<std::uint32_t>(bytes[offset + 3]) << 24);
}

void StoreU32(std::vector<std::uint8_t>& bytes, std::size_t offset, std::uint32_t value) {
  for (int i = 0; i < 4; ++i)
    bytes[offset + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(value >> (8 * i));
}

std::size_t ChunkRecordEnd(const std::vector<std::uint8_t>& bytes, std::size_t chunk) {
  const std::size_t length_at = chunk + 4 + LoadU32(bytes, chunk);
  return length_at + 4 + LoadU32(bytes, length_at);
}

// The error of a damaged bag: from opening it, or else from reading all of its messages.
Error ParseError(std::vector<std::uint8_t> bytes, const BagOptions& options = {}) {
  Result<Bag> bag = Bag::Parse(std::move(bytes), kSource, options);
  if (!bag.ok()) return bag.error();
  testing::ReadOutcome read = testing::ReadMessages(*bag, MessageOrder::kFile);
  EXPECT_TRUE(read.error) << "read to its end although it should not";
  if (!read.error) return Error{ErrorCode::kInvalidArgument, "read although it should not"};
  return *read.error;
}

class BagRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(BagRoundTrip, ReadsBackConnectionsChunksAndMessagesExactly) {
  const WrittenBag written = TestBag(GetParam());
  Result<Bag> bag = Bag::Parse(written.bytes, kSource);
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();

  const std::vector<testing::TestConnection> expected_connections = testing::TestConnections();
  ASSERT_EQ(bag->connections().size(), expected_connections.size());
  for (std::size_t i = 0; i < expected_connections.size(); ++i) {
    const Connection& c = bag->connections()[i];
    const testing::TestConnection& e = expected_connections[i];
    EXPECT_EQ(c.id, e.id);
    EXPECT_EQ(c.topic, e.topic);
    EXPECT_EQ(c.type, e.type);
    EXPECT_EQ(c.md5sum, e.md5sum);
    EXPECT_EQ(c.message_definition, e.message_definition);
    EXPECT_EQ(c.callerid, e.callerid);
    EXPECT_EQ(c.latching, e.latching);
  }
  EXPECT_EQ(bag->Topics(), (std::vector<std::string>{"/camera/pose", "/odom", "/radar"}));

  ASSERT_EQ(bag->chunks().size(), 3U);  // 12 messages, 4 per chunk
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(bag->chunks()[i].compression, GetParam());
    EXPECT_EQ(bag->chunks()[i].file_offset, written.chunk_offsets[i]);
    EXPECT_EQ(bag->chunks()[i].message_count, 4U);
  }

  const std::vector<testing::TestMessage> expected = testing::TestMessages();
  const std::vector<testing::OwnedMessage> messages =
      testing::AllMessages(*bag, MessageOrder::kFile);
  ASSERT_EQ(messages.size(), expected.size());
  EXPECT_EQ(bag->message_count(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE("message " + std::to_string(i));
    EXPECT_EQ(messages[i].connection->id, expected[i].conn);
    EXPECT_EQ(messages[i].receive_time.ns(),
              std::int64_t{expected[i].sec} * 1'000'000'000 + expected[i].nsec);
    EXPECT_TRUE(std::equal(messages[i].data.begin(), messages[i].data.end(),
                           expected[i].data.begin(), expected[i].data.end()));
    EXPECT_EQ(messages[i].chunk_offset, written.chunk_offsets[i / 4]);
  }
}

TEST_P(BagRoundTrip, TimeOrderSortsByReceiveTimeAndKeepsFileOrderOnTies) {
  Result<Bag> bag = Bag::Parse(TestBag(GetParam()).bytes, kSource);
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  const std::vector<testing::OwnedMessage> by_time =
      testing::AllMessages(*bag, MessageOrder::kTime);
  // Receive slots (10 ms units) of messages 0..11 are 2 1 4 3 6 5 8 3 7 10 9 11: sorted, with
  // message 3 before message 7 (both at slot 3) because it comes first in the file.
  const std::vector<int> expected_order = {1, 0, 3, 7, 2, 5, 4, 8, 6, 10, 9, 11};
  ASSERT_EQ(by_time.size(), expected_order.size());
  const std::vector<testing::TestMessage> written = testing::TestMessages();
  for (std::size_t i = 0; i < by_time.size(); ++i) {
    const testing::TestMessage& e = written[static_cast<std::size_t>(expected_order[i])];
    EXPECT_TRUE(
        std::equal(by_time[i].data.begin(), by_time[i].data.end(), e.data.begin(), e.data.end()))
        << "position " << i << " should hold message " << expected_order[i];
  }
}

TEST_P(BagRoundTrip, FiltersByTopic) {
  Result<Bag> bag = Bag::Parse(TestBag(GetParam()).bytes, kSource);
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  const std::vector<testing::OwnedMessage> radar =
      testing::AllMessages(*bag, MessageOrder::kFile, {"/radar"});
  ASSERT_EQ(radar.size(), 4U);
  for (const testing::OwnedMessage& m : radar) EXPECT_EQ(m.connection->topic, "/radar");
  EXPECT_EQ(testing::AllMessages(*bag, MessageOrder::kTime, {"/radar", "/odom"}).size(), 8U);
  EXPECT_TRUE(testing::AllMessages(*bag, MessageOrder::kFile, {"/nothing"}).empty());
}

TEST_P(BagRoundTrip, ReadsAnUnindexedBag) {
  Result<Bag> bag = Bag::Parse(TestBag(GetParam(), /*write_index=*/false).bytes, kSource);
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  EXPECT_FALSE(bag->damage());
  EXPECT_EQ(bag->message_count(), 12U);
  EXPECT_EQ(bag->connections().size(), 3U);
  // The same messages in the same orders as from the index.
  Result<Bag> indexed = Bag::Parse(TestBag(GetParam()).bytes, kSource);
  ASSERT_TRUE(indexed.ok()) << indexed.error().ToString();
  for (const MessageOrder order : {MessageOrder::kFile, MessageOrder::kTime}) {
    const std::vector<testing::OwnedMessage> a = testing::AllMessages(*bag, order);
    const std::vector<testing::OwnedMessage> b = testing::AllMessages(*indexed, order);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].data, b[i].data) << "message " << i;
      EXPECT_EQ(a[i].receive_time, b[i].receive_time) << "message " << i;
    }
  }
}

TEST_P(BagRoundTrip, EveryTruncationIsAnErrorAfterTheMessagesBeforeIt) {
  const WrittenBag written = TestBag(GetParam());
  const std::vector<std::uint8_t>& bytes = written.bytes;
  const std::vector<testing::TestMessage> all = testing::TestMessages();
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    SCOPED_TRACE("cut to " + std::to_string(size) + " bytes");
    Result<Bag> bag = Bag::Parse(
        std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size)),
        kSource);
    if (!bag.ok()) {
      EXPECT_EQ(bag.error().code, ErrorCode::kParseError) << bag.error().ToString();
      continue;
    }
    const testing::ReadOutcome read = testing::ReadMessages(*bag, MessageOrder::kFile);
    ASSERT_TRUE(read.error) << "a bag cut to " << size << " bytes read to its end";
    EXPECT_EQ(read.error->code, ErrorCode::kParseError) << read.error->ToString();
    // The chunks whose record lies wholly before the cut are delivered, exactly as written.
    std::size_t whole_chunks = 0;
    while (whole_chunks < written.chunk_offsets.size() &&
           ChunkRecordEnd(bytes, written.chunk_offsets[whole_chunks]) <= size) {
      ++whole_chunks;
    }
    ASSERT_EQ(read.messages.size(), 4 * whole_chunks);
    for (std::size_t i = 0; i < read.messages.size(); ++i) {
      EXPECT_EQ(read.messages[i].data, all[i].data) << "message " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, BagRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kBz2,
                                           Compression::kLz4),
                         [](const ::testing::TestParamInfo<Compression>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

TEST(Bag, ReadsBagsWithoutMessages) {
  // A closed bag without connections ends where its (empty) index begins.
  Result<Bag> empty = Bag::Parse(testing::WriteBag({}, {}, {}).bytes, kSource);
  ASSERT_TRUE(empty.ok()) << empty.error().ToString();
  EXPECT_EQ(empty->message_count(), 0U);
  EXPECT_TRUE(empty->connections().empty());
  // Connections that never published appear only in the index section.
  Result<Bag> silent =
      Bag::Parse(testing::WriteBag(testing::TestConnections(), {}, {}).bytes, kSource);
  ASSERT_TRUE(silent.ok()) << silent.error().ToString();
  EXPECT_EQ(silent->connections().size(), 3U);
  EXPECT_TRUE(silent->chunks().empty());
  EXPECT_TRUE(testing::AllMessages(*silent, MessageOrder::kTime).empty());
}

TEST(BagErrors, OpenNamesAMissingFile) {
  Result<Bag> bag = Bag::Open("/nonexistent/radcal.bag");
  ASSERT_FALSE(bag.ok());
  EXPECT_EQ(bag.error().code, ErrorCode::kNotFound);
}

TEST(BagErrors, BadMagic) {
  std::vector<std::uint8_t> bytes = TestBag(Compression::kNone).bytes;
  std::vector<std::uint8_t> other = bytes;
  std::copy_n("#ROSBAG V1.2\n", 13, other.begin());
  Error error = ParseError(other);
  EXPECT_EQ(error.code, ErrorCode::kUnsupported);
  EXPECT_EQ(error.message,
            "test.bag: byte 0: bag format '#ROSBAG V1.2\\n' is not supported, only "
            "'#ROSBAG V2.0\\n'");

  std::copy_n("GIF89a\x01\x02 ....", 13, other.begin());
  error = ParseError(other);
  EXPECT_EQ(error.code, ErrorCode::kParseError);
  EXPECT_EQ(
      error.message,
      "test.bag: byte 0: expected the magic '#ROSBAG V2.0\\n', found 'GIF89a\\x01\\x02 ....'");

  error = ParseError({'#', 'R', 'O', 'S'});
  EXPECT_EQ(error.message,
            "test.bag: byte 0: expected the 13-byte magic '#ROSBAG V2.0\\n', found 4 bytes '#ROS'");
}

TEST(BagErrors, TruncatedIndexedBagNamesTheIndexBeyondTheEndAndWhereReadingStopped) {
  const WrittenBag written = TestBag(Compression::kNone);
  std::vector<std::uint8_t> bytes = written.bytes;
  bytes.resize(written.chunk_offsets[1] + 100);
  const std::size_t chunk = written.chunk_offsets[1];
  const std::size_t length_at = chunk + 4 + LoadU32(bytes, chunk);
  Result<Bag> bag = Bag::Parse(bytes, kSource);
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  ASSERT_TRUE(bag->damage());
  EXPECT_EQ(bag->chunks().size(), 1U);
  const std::string expected =
      "test.bag: byte 13: bag header: index_pos " + std::to_string(written.index_pos) +
      " lies beyond the end of the file (" + std::to_string(bytes.size()) +
      " bytes): the file is truncated; test.bag: byte " + std::to_string(length_at) +
      ": chunk record data length " + std::to_string(LoadU32(written.bytes, length_at)) +
      " exceeds the " + std::to_string(bytes.size() - length_at - 4) +
      " bytes that remain of the file";
  EXPECT_EQ(bag->damage()->message, expected);
  const testing::ReadOutcome read = testing::ReadMessages(*bag, MessageOrder::kTime);
  EXPECT_EQ(read.messages.size(), 4U);
  ASSERT_TRUE(read.error);
  EXPECT_EQ(read.error->message, expected);
}

TEST(BagErrors, TruncatedChunkNamesItsDataLength) {
  const WrittenBag written = TestBag(Compression::kNone, /*write_index=*/false);
  const std::size_t chunk = written.chunk_offsets[1];
  const std::size_t length_at = chunk + 4 + LoadU32(written.bytes, chunk);
  const std::uint32_t data_length = LoadU32(written.bytes, length_at);
  std::vector<std::uint8_t> bytes = written.bytes;
  bytes.resize(length_at + 4 + 10);
  const Error error = ParseError(bytes);
  EXPECT_EQ(error.message, "test.bag: byte " + std::to_string(length_at) +
                               ": chunk record data length " + std::to_string(data_length) +
                               " exceeds the 10 bytes that remain of the file");
}

TEST(BagErrors, CorruptRecordHeaderLength) {
  const WrittenBag written = TestBag(Compression::kLz4);
  std::vector<std::uint8_t> bytes = written.bytes;
  const std::size_t chunk = written.chunk_offsets[2];
  StoreU32(bytes, chunk, 0x7FFFFFF0);
  const Error error = ParseError(bytes);
  EXPECT_EQ(error.code, ErrorCode::kParseError);
  EXPECT_EQ(error.message, "test.bag: byte " + std::to_string(chunk) +
                               ": record header length 2147483632 exceeds the " +
                               std::to_string(bytes.size() - chunk - 4) +
                               " bytes that remain of the file");
}

TEST(BagErrors, CorruptRecordDataLengthInsideAChunk) {
  // The chunk's first record is a connection record; break its data length.
  std::vector<testing::TestMessage> messages = testing::TestMessages();
  messages.resize(1);
  testing::BagLayout layout;
  layout.compression = Compression::kNone;
  WrittenBag plain = testing::WriteBag(testing::TestConnections(), messages, layout);
  const std::size_t chunk = plain.chunk_offsets[0];
  const std::size_t data_at = chunk + 4 + LoadU32(plain.bytes, chunk) + 4;
  const std::size_t inner_length_at =
      LoadU32(plain.bytes, data_at) + 4;  // of the connection record
  std::vector<std::uint8_t> bytes = plain.bytes;
  StoreU32(bytes, data_at + inner_length_at, 0xFFFFFFFF);
  const Error error = ParseError(bytes);
  EXPECT_EQ(error.message,
            "test.bag: byte " + std::to_string(data_at + inner_length_at) +
                " (in the chunk at byte " + std::to_string(chunk) +
                "): connection record data length 4294967295 exceeds the " +
                std::to_string(LoadU32(plain.bytes, data_at - 4) - inner_length_at - 4) +
                " bytes that remain of the chunk");
}

TEST(BagErrors, CorruptChunkSize) {
  for (const Compression compression : {Compression::kNone, Compression::kBz2, Compression::kLz4}) {
    SCOPED_TRACE(ToString(compression));
    const WrittenBag written = TestBag(compression);
    const std::size_t chunk = written.chunk_offsets[0];
    const std::size_t size_at = FindBytes(written.bytes, "size=", chunk) + 5;
    const std::uint32_t size = LoadU32(written.bytes, size_at);
    const std::size_t header_length = LoadU32(written.bytes, chunk);
    const std::size_t data_at = chunk + 4 + header_length + 4;
    const std::uint32_t stored = LoadU32(written.bytes, data_at - 4);
    const std::string prefix = "test.bag: byte " + std::to_string(chunk) + ": chunk: ";

    std::vector<std::uint8_t> larger = written.bytes;
    StoreU32(larger, size_at, size + 1);
    std::vector<std::uint8_t> smaller = written.bytes;
    StoreU32(smaller, size_at, size - 1);
    if (compression == Compression::kNone) {
      EXPECT_EQ(ParseError(larger).message,
                prefix + "uncompressed chunk declares size " + std::to_string(size + 1) +
                    ", expected its data length " + std::to_string(stored));
      continue;
    }
    const std::string data = std::string(ToString(compression)) + " data of " +
                             std::to_string(stored) + " bytes at byte " + std::to_string(data_at) +
                             ": ";
    EXPECT_EQ(ParseError(larger).message,
              prefix + data + "decompresses to " + std::to_string(size) +
                  " bytes, expected the declared size of " + std::to_string(size + 1));
    EXPECT_EQ(ParseError(smaller).message, prefix + data +
                                               "decompresses to more than the declared size of " +
                                               std::to_string(size - 1) + " bytes");

    BagOptions small_limit;
    small_limit.max_chunk_bytes = 100;
    EXPECT_EQ(ParseError(written.bytes, small_limit).message,
              prefix + "declares " + std::to_string(size) +
                  " uncompressed bytes, more than the limit of 100 (BagOptions::max_chunk_bytes)");

    // A size field claiming 4 GiB costs no 4 GiB: the stream decides how much is allocated.
    std::vector<std::uint8_t> huge = written.bytes;
    StoreU32(huge, size_at, 0xFFFFFFFF);
    BagOptions no_limit;
    no_limit.max_chunk_bytes = 0xFFFFFFFF;
    EXPECT_EQ(ParseError(huge, no_limit).message,
              prefix + data + "decompresses to " + std::to_string(size) +
                  " bytes, expected the declared size of 4294967295");
  }
}

TEST(BagErrors, CorruptCompressedData) {
  for (const Compression compression : {Compression::kBz2, Compression::kLz4}) {
    SCOPED_TRACE(ToString(compression));
    const WrittenBag written = TestBag(compression);
    const std::size_t chunk = written.chunk_offsets[1];
    const std::size_t data_at = chunk + 4 + LoadU32(written.bytes, chunk) + 4;
    const std::uint32_t stored = LoadU32(written.bytes, data_at - 4);
    std::vector<std::uint8_t> bytes = written.bytes;
    bytes[data_at + stored / 2] ^= 0x5A;
    const Error error = ParseError(bytes);
    EXPECT_EQ(error.code, ErrorCode::kParseError);
    const std::string expected_start =
        "test.bag: byte " + std::to_string(chunk) + ": chunk: " + ToString(compression) +
        " data of " + std::to_string(stored) + " bytes at byte " + std::to_string(data_at) + ": ";
    EXPECT_EQ(error.message.substr(0, expected_start.size()), expected_start) << error.message;
  }
}

TEST(BagErrors, UnknownCompression) {
  const WrittenBag written = TestBag(Compression::kLz4);
  std::vector<std::uint8_t> bytes = written.bytes;
  const std::size_t at = FindBytes(bytes, "compression=lz4", written.chunk_offsets[0]);
  ASSERT_NE(at, std::string::npos);
  std::copy_n("zst", 3, bytes.begin() + static_cast<std::ptrdiff_t>(at + 12));
  const Error error = ParseError(bytes);
  EXPECT_EQ(error.code, ErrorCode::kUnsupported);
  EXPECT_EQ(error.message, "test.bag: byte " + std::to_string(written.chunk_offsets[0]) +
                               ": chunk: compression 'zst' is not supported, expected none, "
                               "bz2 or lz4");
}

TEST(BagErrors, IndexThatContradictsTheChunks) {
  const WrittenBag written = TestBag(Compression::kBz2);
  {  // the first index data record after chunk 0
    std::vector<std::uint8_t> bytes = written.bytes;
    const std::size_t record =
        written.chunk_offsets[0] + 8 + LoadU32(bytes, written.chunk_offsets[0]) +
        LoadU32(bytes, written.chunk_offsets[0] + 4 + LoadU32(bytes, written.chunk_offsets[0]));
    // Chunk 0 holds messages 0..3 of connections 0, 1, 2, 0: its first index record (two
    // entries of connection 0) relabelled as connection 1, which has one message there.
    const std::size_t conn_at = FindBytes(bytes, "conn=", record) + 5;
    StoreU32(bytes, conn_at, 1);
    EXPECT_EQ(ParseError(bytes).message,
              "test.bag: byte " + std::to_string(record) +
                  ": index data: indexes 2 messages of connection 1, the chunk at byte " +
                  std::to_string(written.chunk_offsets[0]) + " holds 1");
  }
  {  // the first chunk info record points elsewhere
    std::vector<std::uint8_t> bytes = written.bytes;
    const std::size_t at = FindBytes(bytes, "chunk_pos=", written.index_pos) + 10;
    StoreU32(bytes, at, 4242);
    const Error error = ParseError(bytes);
    EXPECT_NE(
        error.message.find(": chunk info: chunk_pos 4242 is not the offset of a chunk record"),
        std::string::npos)
        << error.message;
  }
  {  // the bag header counts one chunk too many
    std::vector<std::uint8_t> bytes = written.bytes;
    StoreU32(bytes, FindBytes(bytes, "chunk_count=") + 12, 4);
    EXPECT_EQ(ParseError(bytes).message,
              "test.bag: byte 13: bag header: chunk_count is 4, the index holds 3 chunk info "
              "records");
  }
  {  // a chunk info record's time range misses a message of its chunk
    std::vector<std::uint8_t> bytes = written.bytes;
    const std::size_t info = FindBytes(bytes, "chunk_pos=", written.index_pos);
    const std::size_t end_at = FindBytes(bytes, "end_time=", info) + 9;
    StoreU32(bytes, end_at + 4, LoadU32(bytes, end_at + 4) - 1);  // 1 ns earlier
    const Error error = ParseError(bytes);
    EXPECT_NE(error.message.find(": chunk info: start_time .. end_time ("), std::string::npos)
        << error.message;
    EXPECT_NE(error.message.find("does not cover the messages of the chunk at byte " +
                                 std::to_string(written.chunk_offsets[0])),
              std::string::npos)
        << error.message;
  }
  {  // the index section's copy of connection 2 names another type
    std::vector<std::uint8_t> bytes = written.bytes;
    const std::size_t at = FindBytes(bytes, "type=sensor_msgs/PointCloud2", written.index_pos);
    ASSERT_NE(at, std::string::npos);
    bytes[at + 27] = '3';
    const Error error = ParseError(bytes);
    // The index is read first; the chunk's own copy, read with the chunk, contradicts it.
    EXPECT_EQ(
        error.message.rfind("test.bag: chunk at byte " + std::to_string(written.chunk_offsets[0]) +
                                " (bz2), uncompressed byte ",
                            0),
        0U)
        << error.message;
    EXPECT_NE(error.message.find(": connection: connection 2 (/radar, sensor_msgs/PointCloud2) "
                                 "contradicts its earlier definition (/radar, "
                                 "sensor_msgs/PointCloud3) at test.bag: byte "),
              std::string::npos)
        << error.message;
  }
}

// Hand-made bags: the prologue, then one uncompressed chunk holding `records`.
std::vector<std::uint8_t> BagWithChunk(const std::vector<std::vector<std::uint8_t>>& records) {
  std::vector<std::uint8_t> contents;
  for (const auto& record : records) contents.insert(contents.end(), record.begin(), record.end());
  std::vector<std::uint8_t> bytes = testing::BagPrologue();
  const std::uint8_t chunk_op = 0x05;
  const std::vector<std::uint8_t> chunk = testing::MakeRecord(
      {testing::HeaderField("op", {&chunk_op, 1}), testing::HeaderField("compression", "none"),
       testing::HeaderField("size",
                            testing::U32Bytes(static_cast<std::uint32_t>(contents.size())))},
      contents);
  bytes.insert(bytes.end(), chunk.begin(), chunk.end());
  return bytes;
}

std::vector<std::uint8_t> OpField(std::uint8_t op) {
  return testing::HeaderField("op", {&op, 1});
}

TEST(BagErrors, RecordsThatBreakTheFormat) {
  const std::size_t chunk = 13 + 4096;
  const std::vector<std::uint8_t> empty;
  const std::vector<std::uint8_t> time = testing::U64Bytes(std::uint64_t{999'999'999} << 32 | 5);
  const std::vector<std::uint8_t> chunk_prologue = BagWithChunk({});
  const std::size_t first = chunk_prologue.size();  // the first record inside the chunk
  const std::string at = "test.bag: byte " + std::to_string(first) + " (in the chunk at byte " +
                         std::to_string(chunk) + "): ";

  EXPECT_EQ(
      ParseError(BagWithChunk({testing::MakeRecord(
                     {OpField(0x02), testing::HeaderField("conn", testing::U32Bytes(5)),
                      testing::HeaderField("time", time)},
                     empty)}))
          .message,
      at + "message data: refers to connection 5, which no earlier connection record defines");

  const std::vector<std::uint8_t> bad_time =
      testing::U64Bytes(std::uint64_t{1'000'000'000} << 32 | 5);
  EXPECT_EQ(ParseError(BagWithChunk({testing::MakeRecord(
                           {OpField(0x02), testing::HeaderField("conn", testing::U32Bytes(5)),
                            testing::HeaderField("time", bad_time)},
                           empty)}))
                .message,
            at + "message data: field 'time' has 1000000000 nanoseconds, expected fewer than 1e9");

  EXPECT_EQ(ParseError(BagWithChunk({testing::MakeRecord(
                           {OpField(0x02), testing::HeaderField("conn", testing::U32Bytes(5)),
                            testing::HeaderField("conn", testing::U32Bytes(6))},
                           empty)}))
                .message,
            "test.bag: byte " + std::to_string(first + 4 + 8 + 13) + " (in the chunk at byte " +
                std::to_string(chunk) + "): duplicate field 'conn' in the record header");

  EXPECT_EQ(ParseError(
                BagWithChunk({testing::MakeRecord(
                    {OpField(0x02), testing::HeaderField("conn", std::string_view("ab"))}, empty)}))
                .message,
            at + "message data: expected field 'conn' of 4 bytes, found 2 bytes");

  EXPECT_EQ(ParseError(BagWithChunk({testing::MakeRecord({OpField(0x04)}, empty)})).message,
            at + "expected a connection or message data record inside a chunk, found op 0x04 "
                 "(index data)");

  EXPECT_EQ(
      ParseError(BagWithChunk({testing::MakeRecord({testing::HeaderField("topic", "/x")}, empty)}))
          .message,
      at + "record header has no 'op' field");

  std::vector<std::uint8_t> top_level = testing::BagPrologue();
  const std::vector<std::uint8_t> unknown = testing::MakeRecord({OpField(0x01)}, empty);
  top_level.insert(top_level.end(), unknown.begin(), unknown.end());
  EXPECT_EQ(ParseError(top_level).message,
            "test.bag: byte 4109: expected a chunk, index data, connection or chunk info record, "
            "found op 0x01 (unknown)");
}

TEST(BagErrors, BagMustStartWithItsHeader) {
  std::vector<std::uint8_t> bytes(13);
  std::copy_n("#ROSBAG V2.0\n", 13, bytes.begin());
  EXPECT_EQ(ParseError(bytes).message,
            "test.bag: byte 13: expected the bag header record, found the end of the file");
  const std::vector<std::uint8_t> chunk = testing::MakeRecord({OpField(0x05)}, {});
  bytes.insert(bytes.end(), chunk.begin(), chunk.end());
  EXPECT_EQ(ParseError(bytes).message,
            "test.bag: byte 13: expected the bag header record (op 0x03), found op 0x05 (chunk)");
}

}  // namespace
}  // namespace radcal::rosbag

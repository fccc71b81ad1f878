#include "radcal/ti_mmwave/host_timestamped_chunks.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "radcal/ti_mmwave/frame_packet.hpp"
#include "ti_mmwave_test_support.hpp"

namespace radcal::ti_mmwave {
namespace {

using io::HostTimestampedChunk;
using io::HostTimestampedChunkReader;
using io::kHostChunkPayloadSize;
using io::kHostChunkRecordSize;

std::string Record(std::uint64_t host_ms, std::uint8_t fill) {
  std::string record(kHostChunkRecordSize, static_cast<char>(fill));
  std::memcpy(record.data(), &host_ms, sizeof host_ms);
  return record;
}

TEST(HostTimestampedChunkReader, ReadsRecordsInOrder) {
  std::istringstream in(Record(1762374450909ULL, 0xAB) + Record(1762374450915ULL, 0xCD));
  HostTimestampedChunkReader reader(in, "mem");
  Result<std::optional<HostTimestampedChunk>> first = reader.Next();
  ASSERT_TRUE(first.ok() && first->has_value());
  EXPECT_EQ((*first)->host_time.ns(), 1762374450909LL * 1'000'000);
  ASSERT_EQ((*first)->bytes.size(), kHostChunkPayloadSize);
  EXPECT_EQ((*first)->bytes[0], 0xAB);
  Result<std::optional<HostTimestampedChunk>> second = reader.Next();
  ASSERT_TRUE(second.ok() && second->has_value());
  EXPECT_EQ((*second)->bytes[1023], 0xCD);
  Result<std::optional<HostTimestampedChunk>> end = reader.Next();
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
  EXPECT_EQ(reader.records_read(), 2U);
}

TEST(HostTimestampedChunkReader, PartialTrailingRecordIsAParseError) {
  std::istringstream in(Record(5, 0) + std::string(100, 'x'));
  HostTimestampedChunkReader reader(in, "cut.bin");
  ASSERT_TRUE(reader.Next().ok());
  Result<std::optional<HostTimestampedChunk>> partial = reader.Next();
  ASSERT_FALSE(partial.ok());
  EXPECT_EQ(partial.error().code, ErrorCode::kParseError);
  EXPECT_NE(partial.error().message.find("cut.bin: offset 1032"), std::string::npos)
      << partial.error().message;
}

TEST(HostTimestampedChunkReader, MissingFileIsNotFound) {
  Result<HostTimestampedChunkReader> reader =
      HostTimestampedChunkReader::Open(testing::CapturePath("no_such_capture.bin"));
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.error().code, ErrorCode::kNotFound);
}

TEST(HostTimestampedChunkReader, FrameStampsComeFromTheRecordHostTime) {
  // One packet split over two records: its stamp is the first record's time plus the line time
  // of the bytes before it in that record.
  RadarFrame frame;
  frame.frame_number = 9;
  frame.points.resize(100);  // 40 + 8 + 1600 + 8 + 400 -> 2080 bytes: spans three records
  const std::vector<std::uint8_t> packet = EncodeFramePacket(frame);
  std::string payload(1000, '\0');
  payload.append(packet.begin(), packet.end());
  payload.resize(4 * kHostChunkPayloadSize, '\0');
  std::string container;
  for (std::size_t r = 0; r < 4; ++r) {
    std::string record = Record(1000 + 20 * r, 0);
    record.replace(8, kHostChunkPayloadSize, payload, r * kHostChunkPayloadSize,
                   kHostChunkPayloadSize);
    container += record;
  }
  std::istringstream in(container);
  HostTimestampedChunkReader reader(in, "mem");
  std::vector<UartFrame> frames;
  UartDecoderOptions options;
  options.baud_rate = testing::kExactBaud;
  UartFrameDecoder decoder(options, [&frames](UartFrame&& f) { frames.push_back(std::move(f)); });
  ASSERT_TRUE(ReplayHostTimestampedChunks(reader, decoder).ok());
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].frame.frame_number, 9U);
  EXPECT_EQ(frames[0].arrival.ns(), 1000 * 1'000'000LL + 1000 * testing::kExactByteNs);
}

}  // namespace
}  // namespace radcal::ti_mmwave

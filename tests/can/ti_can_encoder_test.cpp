#include "radcal/can/ti_can_encoder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "can_test_support.hpp"
#include "radcal/ti_mmwave/frame_packet.hpp"

namespace radcal::can {
namespace {

using ::testing::HasSubstr;

struct ExpectedFrame {
  std::uint32_t id;
  std::uint8_t len;
};

/// Frames carry the packet in order: each frame's first min(len, left in its segment) bytes.
/// Checked here from the outside by comparing ids/lengths with a hand-derived table and the
/// concatenated data bytes (without fill) with the packet.
void ExpectFrames(const std::vector<io::CanFrame>& frames, const std::vector<ExpectedFrame>& table,
                  bool fd) {
  ASSERT_EQ(frames.size(), table.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(frames[i].id, table[i].id);
    EXPECT_EQ(frames[i].len, table[i].len);
    EXPECT_TRUE(frames[i].extended);
    EXPECT_EQ(frames[i].fd, fd);
    EXPECT_EQ(frames[i].fd_flags, fd ? (io::kCanFdBrs | io::kCanFdFdf) : 0);
    EXPECT_FALSE(frames[i].rtr);
    EXPECT_TRUE(io::ValidateCanFrame(frames[i]).ok());
  }
}

/// The packet bytes carried by `frames`, given each frame's useful length.
std::vector<std::uint8_t> Carried(const std::vector<io::CanFrame>& frames,
                                  const std::vector<std::size_t>& useful) {
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    bytes.insert(bytes.end(), frames[i].data.begin(),
                 frames[i].data.begin() + static_cast<std::ptrdiff_t>(useful[i]));
  }
  return bytes;
}

void ExpectFill(const io::CanFrame& frame, std::size_t useful) {
  for (std::size_t i = useful; i < frame.len; ++i) EXPECT_EQ(frame.data[i], 0xCC) << "byte " << i;
}

TEST(TiCanOptions, DefaultsAreTheTiIdentifiers) {
  const TiCanOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  EXPECT_EQ(options.HeaderId(), 0xC1U);
  EXPECT_EQ(options.PaddingId(), 0xB1U);
  EXPECT_EQ(options.TlvId(1), 0xD1U);
  EXPECT_EQ(options.TlvId(7), 0xD7U);
  EXPECT_EQ(options.TlvId(9), 0xD9U);
  EXPECT_EQ(options.TlvId(15), 0xDFU);
  EXPECT_EQ(options.TlvId(16), std::nullopt);
  EXPECT_EQ(options.FrameCapacity(), 64U);
  EXPECT_THAT(options.ToString(), HasSubstr("mode=fd header_id=0xC1 tlv_id_base=0xD0"));
}

TEST(TiCanOptions, SensorOffsetIsOredIntoEveryIdentifier) {
  TiCanOptions options;
  options.sensor_offset = 0x300;
  ASSERT_TRUE(options.IsValid());
  EXPECT_EQ(options.HeaderId(), 0x3C1U);
  EXPECT_EQ(options.PaddingId(), 0x3B1U);
  EXPECT_EQ(options.TlvId(1), 0x3D1U);
  EXPECT_EQ(options.TlvId(7), 0x3D7U);
}

TEST(TiCanOptions, RejectsEveryInconsistentSetting) {
  const auto why_invalid = [](const TiCanOptions& options) {
    std::string why;
    EXPECT_FALSE(options.IsValid(&why));
    return why;
  };
  TiCanOptions options;
  options.sensor_offset = 0x800;
  EXPECT_THAT(why_invalid(options), HasSubstr("sensor_offset 0x800 has bits outside"));
  options = {};
  options.header_id = 0xD3;
  EXPECT_THAT(why_invalid(options), HasSubstr("is used twice"));
  options = {};
  options.padding_id = 0x1B1;
  EXPECT_THAT(why_invalid(options), HasSubstr("padding_id 0x1B1 overlaps sensor_offset_mask"));
  options = {};
  options.tlv_id_base = 0x1FFFFFF8;
  EXPECT_THAT(why_invalid(options), HasSubstr("exceeds 29 bits"));
  options = {};
  options.fd_flags = 0x8;
  EXPECT_THAT(why_invalid(options), HasSubstr("fd_flags 0x8"));
  options = {};
  options.max_packet_bytes = 39;
  EXPECT_THAT(why_invalid(options), HasSubstr("max_packet_bytes 39"));
  // Every problem is reported, not only the first.
  options.sensor_offset = 0x800;
  EXPECT_THAT(why_invalid(options), HasSubstr("; "));
  // Without offsets any low identifier is fine, even one that the default mask would forbid.
  options = {};
  options.sensor_offset_mask = 0;
  options.header_id = 0x7C1;
  EXPECT_TRUE(options.IsValid());
}

TEST(TiCanOptions, FilterListPassesTheSchemeIdentifiers) {
  TiCanOptions options;
  options.sensor_offset = 0x200;
  const std::vector<CanIdFilter> one = options.Filters(false);
  ASSERT_EQ(one.size(), 18U);  // header, padding, TLV types 0..15
  EXPECT_EQ(one[0], (CanIdFilter{0x2C1, io::kCanEffMask, true}));
  EXPECT_EQ(one[1], (CanIdFilter{0x2B1, io::kCanEffMask, true}));
  EXPECT_EQ(one[3], (CanIdFilter{0x2D1, io::kCanEffMask, true}));
  const std::vector<CanIdFilter> all = options.Filters(true);
  EXPECT_EQ(all[0].mask, io::kCanEffMask & ~0x700U);
}

TEST(SegmentFrameLength, FdRoundsRemaindersUpClassicDoesNot) {
  EXPECT_EQ(SegmentFrameLength(40, TiCanMode::kFd), 48);
  EXPECT_EQ(SegmentFrameLength(36, TiCanMode::kFd), 48);
  EXPECT_EQ(SegmentFrameLength(8, TiCanMode::kFd), 8);
  EXPECT_EQ(SegmentFrameLength(5, TiCanMode::kFd), 5);
  EXPECT_EQ(SegmentFrameLength(9, TiCanMode::kFd), 12);
  EXPECT_EQ(SegmentFrameLength(13, TiCanMode::kFd), 16);
  EXPECT_EQ(SegmentFrameLength(25, TiCanMode::kFd), 32);
  EXPECT_EQ(SegmentFrameLength(33, TiCanMode::kFd), 48);
  EXPECT_EQ(SegmentFrameLength(49, TiCanMode::kFd), 64);
  EXPECT_EQ(SegmentFrameLength(64, TiCanMode::kFd), 64);
  EXPECT_EQ(SegmentFrameLength(1000, TiCanMode::kFd), 64);
  EXPECT_EQ(SegmentFrameLength(40, TiCanMode::kClassic), 8);
  EXPECT_EQ(SegmentFrameLength(4, TiCanMode::kClassic), 4);
  EXPECT_EQ(SegmentFrameLength(7, TiCanMode::kClassic), 7);
}

RadarFrame FrameWithPoints(std::size_t count) {
  std::mt19937_64 rng(count);
  return testing::RandomRadarFrame(rng, 42, count);
}

// 3 points: header 40 + TLV1 (8 + 48) + TLV7 (8 + 12) = 116 bytes, padded to 128.
TEST(EncodeTiCanFrames, FdThreePointsFollowsTheScheme) {
  const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(FrameWithPoints(3));
  ASSERT_EQ(packet.size(), 128U);
  const auto frames = EncodeTiCanFrames(packet, TiCanOptions{});
  ASSERT_TRUE(frames.ok()) << frames.error().ToString();
  ExpectFrames(*frames, {{0xC1, 48}, {0xD1, 8}, {0xD1, 48}, {0xD7, 8}, {0xD7, 12}, {0xB1, 12}},
               true);
  EXPECT_EQ(Carried(*frames, {40, 8, 48, 8, 12, 12}), packet);
  ExpectFill((*frames)[0], 40);
}

// 10 points: TLV1 payload 160 = 64 + 64 + 32, TLV7 payload 40 -> 48; 256 bytes, no padding.
TEST(EncodeTiCanFrames, FdTenPointsSplitsPayloadsAndSkipsEmptyPadding) {
  const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(FrameWithPoints(10));
  ASSERT_EQ(packet.size(), 256U);
  const auto frames = EncodeTiCanFrames(packet, TiCanOptions{});
  ASSERT_TRUE(frames.ok());
  ExpectFrames(*frames,
               {{0xC1, 48}, {0xD1, 8}, {0xD1, 64}, {0xD1, 64}, {0xD1, 32}, {0xD7, 8}, {0xD7, 48}},
               true);
  EXPECT_EQ(Carried(*frames, {40, 8, 64, 64, 32, 8, 40}), packet);
  ExpectFill((*frames)[6], 40);
}

// The zero-object quirk: TLV 1 of length 0 is a header frame without payload frames.
TEST(EncodeTiCanFrames, ZeroPointsSendsOnlyTheTlvHeader) {
  const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(FrameWithPoints(0));
  ASSERT_EQ(packet.size(), 64U);
  const auto frames = EncodeTiCanFrames(packet, TiCanOptions{});
  ASSERT_TRUE(frames.ok());
  ExpectFrames(*frames, {{0xC1, 48}, {0xD1, 8}, {0xB1, 16}}, true);
  EXPECT_EQ(Carried(*frames, {40, 8, 16}), packet);
}

TEST(EncodeTiCanFrames, ClassicCutsIntoEightByteFramesWithExactRemainders) {
  const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(FrameWithPoints(3));
  TiCanOptions options;
  options.mode = TiCanMode::kClassic;
  const auto frames = EncodeTiCanFrames(packet, options);
  ASSERT_TRUE(frames.ok());
  std::vector<ExpectedFrame> table(5, {0xC1, 8});
  table.push_back({0xD1, 8});
  for (int i = 0; i < 6; ++i) table.push_back({0xD1, 8});
  table.push_back({0xD7, 8});
  table.push_back({0xD7, 8});
  table.push_back({0xD7, 4});
  table.push_back({0xB1, 8});
  table.push_back({0xB1, 4});
  ExpectFrames(*frames, table, false);
  std::vector<std::size_t> useful;
  for (const io::CanFrame& frame : *frames) useful.push_back(frame.len);
  EXPECT_EQ(Carried(*frames, useful), packet);
}

TEST(EncodeTiCanFrames, SensorOffsetAppearsOnEveryFrame) {
  TiCanOptions options;
  options.sensor_offset = 0x500;
  const auto frames = EncodeTiCanFrames(ti_mmwave::EncodeFramePacket(FrameWithPoints(3)), options);
  ASSERT_TRUE(frames.ok());
  ExpectFrames(*frames,
               {{0x5C1, 48}, {0x5D1, 8}, {0x5D1, 48}, {0x5D7, 8}, {0x5D7, 12}, {0x5B1, 12}}, true);
}

TEST(EncodeTiCanRecords, StampsHeaderFirstThenSpaced) {
  const std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(FrameWithPoints(3));
  const auto records = EncodeTiCanRecords(packet, TiCanOptions{}, Timestamp(5'000'000'000),
                                          std::chrono::microseconds(10), "can1");
  ASSERT_TRUE(records.ok());
  ASSERT_EQ(records->size(), 6U);
  EXPECT_EQ((*records)[0].stamp, Timestamp(5'000'000'000));
  EXPECT_EQ((*records)[5].stamp, Timestamp(5'000'050'000));
  EXPECT_EQ((*records)[3].interface, "can1");
}

TEST(EncodeTiCanFrames, RejectsMalformedPackets) {
  std::vector<std::uint8_t> packet = ti_mmwave::EncodeFramePacket(FrameWithPoints(3));
  const TiCanOptions options;

  std::vector<std::uint8_t> short_packet(packet.begin(), packet.end() - 1);
  auto result = EncodeTiCanFrames(short_packet, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().code, ErrorCode::kParseError);
  EXPECT_THAT(result.error().message, HasSubstr("shorter than its totalPacketLen 128"));

  std::vector<std::uint8_t> unknown_type = packet;
  unknown_type[40] = 20;  // first TLV type
  result = EncodeTiCanFrames(unknown_type, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().code, ErrorCode::kUnsupported);
  EXPECT_THAT(result.error().message, HasSubstr("TLV type 20 has no CAN identifier"));

  std::vector<std::uint8_t> overrun = packet;
  overrun[44] = 200;  // first TLV length 200 > 128 - 48
  result = EncodeTiCanFrames(overrun, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().code, ErrorCode::kParseError);
  EXPECT_THAT(result.error().message, HasSubstr("overruns totalPacketLen 128"));

  std::vector<std::uint8_t> no_magic = packet;
  no_magic[0] = 0;
  EXPECT_FALSE(EncodeTiCanFrames(no_magic, options).ok());
}

}  // namespace
}  // namespace radcal::can

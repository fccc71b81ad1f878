#include "radcal/ti_mmwave/frame_packet.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace radcal::ti_mmwave {
namespace {

std::uint32_t Bits(float value) {
  return std::bit_cast<std::uint32_t>(value);
}

void ExpectBitExact(const RadarFrame& expected, const RadarFrame& actual) {
  ASSERT_EQ(expected.frame_number, actual.frame_number);
  ASSERT_EQ(expected.points.size(), actual.points.size());
  for (std::size_t i = 0; i < expected.points.size(); ++i) {
    const RadarPoint& e = expected.points[i];
    const RadarPoint& a = actual.points[i];
    EXPECT_EQ(Bits(e.x_m), Bits(a.x_m)) << "point " << i;
    EXPECT_EQ(Bits(e.y_m), Bits(a.y_m)) << "point " << i;
    EXPECT_EQ(Bits(e.z_m), Bits(a.z_m)) << "point " << i;
    EXPECT_EQ(Bits(e.doppler_mps), Bits(a.doppler_mps)) << "point " << i;
    EXPECT_EQ(Bits(e.snr_db), Bits(a.snr_db)) << "point " << i;
    EXPECT_EQ(Bits(e.noise_db), Bits(a.noise_db)) << "point " << i;
  }
}

/// Random finite floats of every magnitude (random bit patterns minus NaN/inf), plus signed
/// zeros and denormals, so that "bit-exact" is tested beyond values a sensor would send.
float RandomFloat(std::mt19937& rng) {
  for (;;) {
    const float value = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    if (std::isfinite(value)) return value;
  }
}

RadarFrame RandomFrame(std::mt19937& rng, std::size_t num_points) {
  RadarFrame frame;
  frame.frame_number = static_cast<std::uint32_t>(rng());
  std::uniform_int_distribution<int> tenths(std::numeric_limits<std::int16_t>::min(),
                                            std::numeric_limits<std::int16_t>::max());
  for (std::size_t i = 0; i < num_points; ++i) {
    RadarPoint point;
    point.x_m = RandomFloat(rng);
    point.y_m = i == 0 ? -0.0F : RandomFloat(rng);
    point.z_m = i == 1 ? std::numeric_limits<float>::denorm_min() : RandomFloat(rng);
    point.doppler_mps = RandomFloat(rng);
    point.snr_db = DecibelsFromTenths(static_cast<std::int16_t>(tenths(rng)));
    point.noise_db = DecibelsFromTenths(static_cast<std::int16_t>(tenths(rng)));
    frame.points.push_back(point);
  }
  return frame;
}

TEST(FramePacket, EncodeDecodeRoundTripIsBitExact) {
  std::mt19937 rng(7);
  for (std::size_t trial = 0; trial < 300; ++trial) {
    const RadarFrame frame = RandomFrame(rng, trial % 97);
    PacketEncodeOptions options;
    options.time_cpu_cycles = static_cast<std::uint32_t>(rng());
    const std::vector<std::uint8_t> packet = EncodeFramePacket(frame, options);
    ASSERT_EQ(packet.size() % kPacketAlignment, 0U);
    Result<DecodedPacket> decoded = DecodeFramePacket(packet);
    ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
    ExpectBitExact(frame, decoded->frame);
    EXPECT_EQ(decoded->header.version, 0x03060000U);
    EXPECT_EQ(decoded->header.platform, 0xA1843U);
    EXPECT_EQ(decoded->header.time_cpu_cycles, options.time_cpu_cycles);
    EXPECT_EQ(decoded->header.total_packet_len, packet.size());
    EXPECT_EQ(decoded->header.header_size, kHeaderSizeSdk3);
    EXPECT_EQ(decoded->has_side_info, !frame.points.empty());
  }
}

TEST(FramePacket, ZeroObjectFrameHasEmptyPointTlvAndNoSideInfo) {
  RadarFrame frame;
  frame.frame_number = 265;
  const std::vector<std::uint8_t> packet = EncodeFramePacket(frame);
  ASSERT_EQ(packet.size(), 64U);  // 40 header + 8 TLV header, padded to 64
  Result<DecodedPacket> decoded = DecodeFramePacket(packet);
  ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
  EXPECT_TRUE(decoded->frame.points.empty());
  EXPECT_EQ(decoded->tlv_types, std::vector<std::uint32_t>{tlv_type::kDetectedPoints});
  EXPECT_FALSE(decoded->has_side_info);
  for (std::size_t i = 48; i < packet.size(); ++i) EXPECT_EQ(packet[i], 0x0F);
}

TEST(FramePacket, SideInfoSaturatesAndRoundsToTenths) {
  RadarFrame frame;
  frame.points.push_back(RadarPoint{1, 2, 3, 4, 12.34F, -1e9F});
  frame.points.push_back(RadarPoint{1, 2, 3, 4, 1e9F, std::numeric_limits<float>::quiet_NaN()});
  Result<DecodedPacket> decoded = DecodeFramePacket(EncodeFramePacket(frame));
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(decoded->frame.points[0].snr_db, DecibelsFromTenths(123));
  EXPECT_EQ(decoded->frame.points[0].noise_db, DecibelsFromTenths(-32768));
  EXPECT_EQ(decoded->frame.points[1].snr_db, DecibelsFromTenths(32767));
  EXPECT_EQ(decoded->frame.points[1].noise_db, DecibelsFromTenths(-32768));
}

void Put32(std::vector<std::uint8_t>& bytes, std::size_t offset, std::uint32_t value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
}
void Put16(std::vector<std::uint8_t>& bytes, std::size_t offset, std::uint16_t value) {
  std::memcpy(bytes.data() + offset, &value, sizeof value);
}

/// An SDK 1.x/2.x packet, built by hand from the layout in frame_packet.hpp.
std::vector<std::uint8_t> QFormatPacket(std::uint32_t version, std::uint32_t platform,
                                        std::size_t header_size) {
  const std::size_t used = header_size + 8 + 4 + 2 * 12;
  std::vector<std::uint8_t> bytes((used + 31) / 32 * 32, 0x0F);
  std::copy(kMagicWord.begin(), kMagicWord.end(), bytes.begin());
  Put32(bytes, 8, version);
  Put32(bytes, 12, static_cast<std::uint32_t>(bytes.size()));
  Put32(bytes, 16, platform);
  Put32(bytes, 20, 42);  // frame number
  Put32(bytes, 28, 2);   // objects
  Put32(bytes, 32, 1);   // TLVs
  std::size_t o = header_size;
  Put32(bytes, o, 1);
  Put32(bytes, o + 4, 4 + 2 * 12);
  Put16(bytes, o + 8, 2);   // numObj
  Put16(bytes, o + 10, 7);  // Q7: 1 m = 128
  const std::int16_t xyz[2][3] = {{128, 256, -64}, {-1, 0, 32767}};
  for (int p = 0; p < 2; ++p) {
    const std::size_t b = o + 12 + static_cast<std::size_t>(p) * 12;
    Put16(bytes, b, 10);                                  // range index
    Put16(bytes, b + 2, static_cast<std::uint16_t>(-3));  // doppler index
    Put16(bytes, b + 4, 999);                             // peak value
    for (int k = 0; k < 3; ++k) {
      Put16(bytes, b + 6 + static_cast<std::size_t>(k) * 2, static_cast<std::uint16_t>(xyz[p][k]));
    }
  }
  return bytes;
}

TEST(FramePacket, DecodesQFormatPointsOfSdk2With40ByteHeader) {
  const std::vector<std::uint8_t> packet = QFormatPacket(0x02000004, 0xA1642, 40);
  Result<DecodedPacket> decoded = DecodeFramePacket(packet);
  ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
  EXPECT_EQ(decoded->header.header_size, kHeaderSizeSdk3);
  ASSERT_EQ(decoded->frame.points.size(), 2U);
  EXPECT_EQ(decoded->frame.points[0].x_m, 1.0F);
  EXPECT_EQ(decoded->frame.points[0].y_m, 2.0F);
  EXPECT_EQ(decoded->frame.points[0].z_m, -0.5F);
  EXPECT_EQ(decoded->frame.points[1].x_m, -1.0F / 128);
  EXPECT_EQ(decoded->frame.points[1].z_m, 32767.0F / 128);
  EXPECT_EQ(decoded->frame.points[0].doppler_mps, 0.0F);  // no velocity scale in the packet
}

TEST(FramePacket, DecodesSdk1And14xxPacketsWith36ByteHeader) {
  for (const auto& [version, platform] :
       {std::pair{0x01020000U, 0xA1642U}, std::pair{0x02010000U, 0xA1443U}}) {
    Result<DecodedPacket> decoded = DecodeFramePacket(QFormatPacket(version, platform, 36));
    ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
    EXPECT_EQ(decoded->header.header_size, kHeaderSizeSdk1);
    EXPECT_EQ(decoded->header.sub_frame_number, 0U);
    ASSERT_EQ(decoded->frame.points.size(), 2U);
    EXPECT_EQ(decoded->frame.points[0].y_m, 2.0F);
  }
}

TEST(FramePacket, RejectsMalformedPackets) {
  RadarFrame frame;
  frame.frame_number = 5;
  frame.points.resize(3);
  const std::vector<std::uint8_t> good = EncodeFramePacket(frame);
  ASSERT_TRUE(DecodeFramePacket(good).ok());

  auto expect_error = [](const std::vector<std::uint8_t>& bytes, const char* why) {
    Result<DecodedPacket> decoded = DecodeFramePacket(bytes);
    ASSERT_FALSE(decoded.ok()) << why;
    EXPECT_EQ(decoded.error().code, ErrorCode::kParseError) << why;
    EXPECT_FALSE(decoded.error().message.empty()) << why;
  };
  std::vector<std::uint8_t> bytes = good;
  bytes[0] = 0x03;
  expect_error(bytes, "magic word");
  expect_error(std::vector<std::uint8_t>(good.begin(), good.begin() + 39), "short header");
  expect_error(std::vector<std::uint8_t>(good.begin(), good.end() - 1), "short packet");
  bytes = good;
  Put32(bytes, 12, 100);
  expect_error(bytes, "length not a multiple of 32");
  bytes = good;
  Put32(bytes, 12, 32);
  expect_error(bytes, "length below the header");
  bytes = good;
  Put32(bytes, 28, 4);
  expect_error(bytes, "object count disagrees with TLV 1");
  bytes = good;
  Put32(bytes, 44, 3 * 16 + 4);
  expect_error(bytes, "TLV 1 length not a multiple of 16");
  bytes = good;
  Put32(bytes, 32, 3);
  expect_error(bytes, "more TLVs than fit");
  bytes = good;
  Put32(bytes, 44 + 3 * 16 + 8, 8);
  expect_error(bytes, "side info for 2 of 3 points");
  bytes = good;
  Put32(bytes, 44, 0xFFFFFFF0U);
  expect_error(bytes, "TLV length beyond the packet");
  bytes = good;
  bytes.resize(good.size() + 32, 0);
  Put32(bytes, 12, static_cast<std::uint32_t>(bytes.size()));
  expect_error(bytes, "a whole padding block");
}

TEST(FramePacket, IgnoresBytesAfterTheAnnouncedLength) {
  RadarFrame frame;
  frame.points.resize(2);
  std::vector<std::uint8_t> bytes = EncodeFramePacket(frame);
  bytes.insert(bytes.end(), 100, 0xCC);
  EXPECT_TRUE(DecodeFramePacket(bytes).ok());
}

}  // namespace
}  // namespace radcal::ti_mmwave

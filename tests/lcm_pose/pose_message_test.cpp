#include "radcal/lcm_pose/pose_message.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <radcal/pose_t.hpp>
#include <radcal_test/heartbeat_t.hpp>
#include <random>
#include <vector>

namespace radcal::lcm_pose {
namespace {

PoseMessage UnusualMessage() {
  PoseMessage message;
  message.stamp_ns = -1'234'567'890'123'456'789;  // a sensor clock may be anything
  message.world_frame = "orb_slam3_map";
  message.body_frame = "camera_left";
  message.p_world_body = Eigen::Vector3d(1e-300, -4.25, 123456.789);
  // Not normalised: the wire carries what the sender wrote, judging it is the validator's job.
  message.q_world_body_wxyz = Eigen::Vector4d(0.5, -0.5, 0.5000001, std::nextafter(0.5, 1.0));
  Eigen::Matrix<double, 6, 6> covariance;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) covariance(r, c) = 10.0 * r + c + 0.125;  // every entry distinct
  }
  message.covariance = covariance;
  message.segment = 0xFFFF'FFFFu;
  message.metric = false;
  return message;
}

bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

void ExpectSameMessage(const PoseMessage& a, const PoseMessage& b) {
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_EQ(a.world_frame, b.world_frame);
  EXPECT_EQ(a.body_frame, b.body_frame);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(SameBits(a.p_world_body[i], b.p_world_body[i])) << i;
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(SameBits(a.q_world_body_wxyz[i], b.q_world_body_wxyz[i])) << i;
  }
  ASSERT_EQ(a.covariance.has_value(), b.covariance.has_value());
  if (a.covariance) {
    for (int i = 0; i < 36; ++i)
      EXPECT_TRUE(SameBits(a.covariance->data()[i], b.covariance->data()[i]));
  }
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.metric, b.metric);
}

TEST(PoseMessage, RoundTripIsBitExact) {
  const PoseMessage sent = UnusualMessage();
  const std::vector<std::uint8_t> bytes = EncodePoseMessage(sent);
  const Result<PoseMessage> received = DecodePoseMessage(bytes.data(), bytes.size());
  ASSERT_TRUE(received.ok()) << received.error().ToString();
  ExpectSameMessage(sent, *received);
}

TEST(PoseMessage, RoundTripWithoutCovarianceOrNames) {
  PoseMessage sent;
  sent.stamp_ns = 42;
  sent.metric = true;
  const std::vector<std::uint8_t> bytes = EncodePoseMessage(sent);
  const Result<PoseMessage> received = DecodePoseMessage(bytes.data(), bytes.size());
  ASSERT_TRUE(received.ok()) << received.error().ToString();
  ExpectSameMessage(sent, *received);
  EXPECT_FALSE(received->covariance.has_value());
}

TEST(PoseMessage, WireFollowsTheLcmDefinition) {
  const PoseMessage sent = UnusualMessage();
  const std::vector<std::uint8_t> bytes = EncodePoseMessage(sent);
  // fingerprint, stamp, two strings (int32 length, bytes, NUL), then the fixed fields.
  const std::size_t expected_size = 8 + 8 + (4 + sent.world_frame.size() + 1) +
                                    (4 + sent.body_frame.size() + 1) + 3 * 8 + 4 * 8 + 1 + 36 * 8 +
                                    4 + 1;
  EXPECT_EQ(bytes.size(), expected_size);

  // The generated type reads the same bytes: the covariance is row-major on the wire and the
  // unsigned segment travels bit for bit in the int32.
  radcal::pose_t wire;
  ASSERT_EQ(wire.decode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  EXPECT_EQ(wire.has_covariance, 1);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) EXPECT_EQ(wire.covariance[6 * r + c], (*sent.covariance)(r, c));
  }
  EXPECT_EQ(wire.segment, -1);
  EXPECT_EQ(wire.orientation_wxyz[0], sent.q_world_body_wxyz[0]);  // w first
  EXPECT_EQ(wire.metric, 0);
}

TEST(PoseMessage, MakePoseMessageCopiesAStampedPose) {
  StampedPose pose;
  pose.stamp = Timestamp(1'700'000'000'123'456'789);
  pose.q_world_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  pose.p_world_body = Eigen::Vector3d(1, 2, 3);
  pose.segment = 7;
  const PoseMessage message = MakePoseMessage(pose, "map", "cam", true);
  EXPECT_EQ(message.stamp_ns, pose.stamp.ns());
  EXPECT_EQ(message.q_world_body_wxyz,
            Eigen::Vector4d(pose.q_world_body.w(), pose.q_world_body.x(), pose.q_world_body.y(),
                            pose.q_world_body.z()));
  EXPECT_EQ(message.p_world_body, pose.p_world_body);
  EXPECT_FALSE(message.covariance.has_value());
  EXPECT_EQ(message.segment, 7u);
  EXPECT_EQ(message.world_frame, "map");
  EXPECT_EQ(message.body_frame, "cam");
  EXPECT_TRUE(message.metric);
}

TEST(PoseMessage, AnotherTypeIsUnsupported) {
  radcal_test::heartbeat_t heartbeat;
  heartbeat.stamp_ns = 5;
  heartbeat.sender = "gnss";
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(heartbeat.getEncodedSize()));
  ASSERT_GT(heartbeat.encode(bytes.data(), 0, static_cast<int>(bytes.size())), 0);
  const Result<PoseMessage> decoded = DecodePoseMessage(bytes.data(), bytes.size());
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(decoded.error().message.find("not radcal.pose_t"), std::string::npos);
}

TEST(PoseMessage, EveryTruncationIsAParseError) {
  const std::vector<std::uint8_t> bytes = EncodePoseMessage(UnusualMessage());
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    const Result<PoseMessage> decoded = DecodePoseMessage(bytes.data(), size);
    ASSERT_FALSE(decoded.ok()) << size;
    EXPECT_EQ(decoded.error().code, ErrorCode::kParseError)
        << size << ": " << decoded.error().message;
  }
}

TEST(PoseMessage, TrailingBytesAreAParseError) {
  std::vector<std::uint8_t> bytes = EncodePoseMessage(UnusualMessage());
  bytes.push_back(0);
  const Result<PoseMessage> decoded = DecodePoseMessage(bytes.data(), bytes.size());
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.error().code, ErrorCode::kParseError);
}

// The lcm-gen decoder would build a string of size_t(-1) bytes from these lengths.
TEST(PoseMessage, HostileStringLengthsAreParseErrors) {
  const std::vector<std::uint8_t> good = EncodePoseMessage(UnusualMessage());
  constexpr std::size_t kWorldLengthAt = 16;  // after fingerprint and stamp
  for (const std::uint32_t length : {0u, 0xFFFF'FFFFu, 0x8000'0000u, 0x7FFF'FFFFu}) {
    std::vector<std::uint8_t> bytes = good;
    for (int i = 0; i < 4; ++i)
      bytes[kWorldLengthAt + i] = static_cast<std::uint8_t>(length >> (24 - 8 * i));
    const Result<PoseMessage> decoded = DecodePoseMessage(bytes.data(), bytes.size());
    ASSERT_FALSE(decoded.ok()) << length;
    EXPECT_EQ(decoded.error().code, ErrorCode::kParseError);
    EXPECT_NE(decoded.error().message.find("world_frame length"), std::string::npos)
        << decoded.error().message;
  }
  std::vector<std::uint8_t> no_nul = good;
  const std::size_t world_nul_at = kWorldLengthAt + 4 + UnusualMessage().world_frame.size();
  no_nul[world_nul_at] = 'x';
  EXPECT_FALSE(DecodePoseMessage(no_nul.data(), no_nul.size()).ok());
  std::vector<std::uint8_t> inner_nul = good;
  inner_nul[kWorldLengthAt + 4 + 2] = 0;
  const Result<PoseMessage> decoded = DecodePoseMessage(inner_nul.data(), inner_nul.size());
  ASSERT_FALSE(decoded.ok());
  EXPECT_NE(decoded.error().message.find("contains a NUL"), std::string::npos);
}

// Random damage: every input is either refused or decodes to a message whose encoding is a fixed
// point (decode(encode(m)) == m), so nothing a network delivers is half understood.
TEST(PoseMessage, RandomDamageIsRefusedOrDecodedExactly) {
  const std::vector<std::uint8_t> good = EncodePoseMessage(UnusualMessage());
  std::mt19937 rng(20240607);
  std::uniform_int_distribution<std::size_t> position(0, good.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> damage_count(1, 4);
  int accepted = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<std::uint8_t> bytes = good;
    for (int k = damage_count(rng); k > 0; --k)
      bytes[position(rng)] = static_cast<std::uint8_t>(byte(rng));
    if (trial % 3 == 0) bytes.resize(position(rng));
    const Result<PoseMessage> decoded = DecodePoseMessage(bytes.data(), bytes.size());
    if (!decoded.ok()) continue;
    ++accepted;
    const std::vector<std::uint8_t> again = EncodePoseMessage(*decoded);
    const Result<PoseMessage> redecoded = DecodePoseMessage(again.data(), again.size());
    ASSERT_TRUE(redecoded.ok()) << redecoded.error().ToString();
    ExpectSameMessage(*decoded, *redecoded);
  }
  // Damage to the numeric fields leaves a valid message: the check above did run.
  EXPECT_GT(accepted, 1000);
}

}  // namespace
}  // namespace radcal::lcm_pose

#include "radcal/rosbag/pose_message.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "read_messages.hpp"
#include "ros_serializer.hpp"
#include "test_bags.hpp"

namespace radcal::rosbag {
namespace {

using testing::RosStamp;
using testing::SerializeOdometry;
using testing::SerializePoseStamped;

const Timestamp kReceive(std::int64_t{1'600'000'000} * 1'000'000'000 + 1);
const RosStamp kStamp{3, 1'600'000'000, 250'000'000, "map"};
constexpr std::int64_t kStampNs = std::int64_t{1'600'000'000} * 1'000'000'000 + 250'000'000;

void ExpectPose(const StampedPose& pose, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  EXPECT_EQ(pose.p_world_body, p);
  // A quaternion from Eigen's AngleAxis is unit to rounding level, so it is kept bit-exactly.
  EXPECT_EQ(pose.q_world_body.coeffs(), q.coeffs());
}

TEST(PoseStamped, DecodesPositionOrientationAndStamp) {
  const Eigen::Vector3d p(1.5, -2.25, 1e-3);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 0.6, 0.8)));
  Result<StampedPose> pose = DecodePoseStamped(SerializePoseStamped(kStamp, p, q), kReceive);
  ASSERT_TRUE(pose.ok()) << pose.error().ToString();
  ExpectPose(*pose, p, q);
  EXPECT_EQ(pose->stamp.ns(), kStampNs);

  Result<StampedPose> unstamped =
      DecodePoseStamped(SerializePoseStamped({3, 0, 0, "map"}, p, q), kReceive);
  ASSERT_TRUE(unstamped.ok()) << unstamped.error().ToString();
  EXPECT_EQ(unstamped->stamp, kReceive);
}

TEST(PoseStamped, NormalisesANearlyUnitQuaternionAndRejectsOthers) {
  const Eigen::Vector3d p(0, 0, 0);
  const Eigen::Quaterniond nearly(1.0005, 0, 0, 0);
  Result<StampedPose> pose = DecodePoseStamped(SerializePoseStamped(kStamp, p, nearly), kReceive);
  ASSERT_TRUE(pose.ok()) << pose.error().ToString();
  EXPECT_NEAR(pose->q_world_body.norm(), 1.0, 1e-15);

  const Eigen::Quaterniond zero(0, 0, 0, 0);
  Result<StampedPose> bad = DecodePoseStamped(SerializePoseStamped(kStamp, p, zero), kReceive);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message,
            "geometry_msgs/PoseStamped: expected a unit quaternion (norm within 1e-3 of 1), found "
            "norm 0");

  const Eigen::Vector3d nan(0, std::nan(""), 0);
  EXPECT_EQ(DecodePoseStamped(SerializePoseStamped(kStamp, nan, nearly), kReceive).error().message,
            "geometry_msgs/PoseStamped: position or orientation is not finite");
}

TEST(PoseStamped, TruncatedOrLongerMessagesAreErrors) {
  const std::vector<std::uint8_t> good =
      SerializePoseStamped(kStamp, {1, 2, 3}, Eigen::Quaterniond::Identity());
  for (std::size_t size = 0; size < good.size(); ++size) {
    EXPECT_FALSE(DecodePoseStamped(std::span(good).first(size), kReceive).ok()) << size;
  }
  // seq 4 + stamp 8 + "map" 7 + position 24: orientation.w at byte 67.
  EXPECT_EQ(DecodePoseStamped(std::span(good).first(70), kReceive).error().message,
            "geometry_msgs/PoseStamped: byte 67 ('pose.orientation.w'): expected 8 bytes, found 3");
  std::vector<std::uint8_t> longer = good;
  longer.resize(good.size() + 8);
  EXPECT_EQ(DecodePoseStamped(longer, kReceive).error().message,
            "geometry_msgs/PoseStamped: 8 bytes follow the end of the message at byte 75");
}

TEST(Odometry, DecodesThePoseAndIgnoresCovarianceAndTwist) {
  const Eigen::Vector3d p(-4, 5, 6.5);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(-2.0, Eigen::Vector3d(1, 0, 0)));
  const std::vector<std::uint8_t> data = SerializeOdometry(kStamp, "base_link", p, q);
  Result<StampedPose> pose = DecodeOdometry(data, kReceive);
  ASSERT_TRUE(pose.ok()) << pose.error().ToString();
  ExpectPose(*pose, p, q);
  EXPECT_EQ(pose->stamp.ns(), kStampNs);
  // The twist covariance is the last 288 bytes: a message without it is incomplete.
  Result<StampedPose> cut = DecodeOdometry(std::span(data).first(data.size() - 288), kReceive);
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().message, "nav_msgs/Odometry: byte " + std::to_string(data.size() - 288) +
                                     " ('twist.covariance'): expected 8 bytes, found 0");
  // A PoseStamped is no Odometry, even though it starts the same way.
  EXPECT_FALSE(DecodeOdometry(SerializePoseStamped(kStamp, p, q), kReceive).ok());
}

TEST(PoseMessages, ReadPosesFromABag) {
  for (const Compression compression : {Compression::kNone, Compression::kBz2, Compression::kLz4}) {
    SCOPED_TRACE(ToString(compression));
    Result<Bag> bag = Bag::Parse(testing::TestBag(compression).bytes, "test.bag");
    ASSERT_TRUE(bag.ok()) << bag.error().ToString();
    for (const std::string& topic : {testing::kPoseTopic, testing::kOdometryTopic}) {
      SCOPED_TRACE(topic);
      Result<std::vector<StampedPose>> poses = ReadPoses(*bag, topic);
      ASSERT_TRUE(poses.ok()) << poses.error().ToString();
      // PoseStamped: k = 0, 3, 6, 9 (slots 2, 3, 8, 10); Odometry: k = 1, 4, 7, 10 (slots 1,
      // 6, 3, 9), so in time order 1, 7, 4, 10.
      const std::vector<int> ks = topic == testing::kPoseTopic ? std::vector<int>{0, 3, 6, 9}
                                                               : std::vector<int>{1, 7, 4, 10};
      ASSERT_EQ(poses->size(), ks.size());
      for (std::size_t i = 0; i < ks.size(); ++i) {
        const int k = ks[i];
        const StampedPose& pose = (*poses)[i];
        ExpectPose(pose, testing::TestPosition(k), testing::TestOrientation(k));
        EXPECT_EQ(pose.stamp.ns(), std::int64_t{testing::kBaseSec} * 1'000'000'000 +
                                       testing::TestNsec(k) + 5'000'000);
      }
    }
    Result<std::vector<StampedPose>> radar = ReadPoses(*bag, testing::kRadarTopic);
    ASSERT_FALSE(radar.ok());
    EXPECT_EQ(radar.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(radar.error().message,
              "test.bag: topic /radar carries sensor_msgs/PointCloud2, expected "
              "geometry_msgs/PoseStamped or nav_msgs/Odometry");
    EXPECT_EQ(ReadPoses(*bag, "/none").error().code, ErrorCode::kNotFound);

    const std::vector<testing::OwnedMessage> odometries =
        testing::AllMessages(*bag, MessageOrder::kFile, {testing::kOdometryTopic});
    ASSERT_FALSE(odometries.empty());
    const BagMessage odometry = odometries.front().view();
    Result<StampedPose> wrong = DecodePoseStamped(odometry);
    ASSERT_FALSE(wrong.ok());
    EXPECT_EQ(wrong.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(wrong.error().message,
              DescribeMessage(odometry) +
                  ": expected a geometry_msgs/PoseStamped message, found nav_msgs/Odometry");
  }
}

}  // namespace
}  // namespace radcal::rosbag

// The small bag the rosbag tests share: three connections (PoseStamped, Odometry, PointCloud2),
// twelve messages recorded out of time order (as a recorder with several subscriber threads
// writes them), with one tie in time, cut into chunks of four messages.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "bag_writer.hpp"
#include "radcal/rosbag/point_cloud2.hpp"
#include "radcal/rosbag/pose_message.hpp"
#include "ros_serializer.hpp"

namespace radcal::rosbag::testing {

inline const std::string kPoseTopic = "/camera/pose";
inline const std::string kOdometryTopic = "/odom";
inline const std::string kRadarTopic = "/radar";
constexpr std::uint32_t kBaseSec = 1'700'000'000;

inline std::vector<TestConnection> TestConnections() {
  return {
      {0, kPoseTopic, std::string(kPoseStampedType), std::string(kPoseStampedMd5sum),
       "Header header\ngeometry_msgs/Pose pose\n", "/camera_node", false},
      {1, kOdometryTopic, std::string(kOdometryType), std::string(kOdometryMd5sum),
       "Header header\nstring child_frame_id\n...\n", "", true},
      {2, kRadarTopic, std::string(kPointCloud2Type), std::string(kPointCloud2Md5sum),
       "Header header\nuint32 height\n...\n", "/ti_mmwave", false},
  };
}

/// Pose number k of the test sequence: a unit quaternion and a position that differ per k.
inline Eigen::Quaterniond TestOrientation(int k) {
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(0.1 * k + 0.05, Eigen::Vector3d(1, 2, 3).normalized()));
}
inline Eigen::Vector3d TestPosition(int k) {
  return {0.5 * k, -0.25 * k + 1.0, 1.0 / (k + 3)};
}

/// Radar points in ROS axes for message k.
inline std::vector<RosRadarPoint> TestRadarPoints(int k) {
  std::vector<RosRadarPoint> points;
  for (int i = 0; i <= k % 4; ++i) {
    points.push_back({1.0F + 0.5F * static_cast<float>(i), 0.25F * static_cast<float>(k - i),
                      -0.125F * static_cast<float>(i), 10.0F + static_cast<float>(i),
                      -0.5F + 0.25F * static_cast<float>(k)});
  }
  return points;
}

/// Receive time of message k, in nanoseconds within kBaseSec: deliberately not monotonic in k,
/// and messages 3 and 7 share a time.
inline std::uint32_t TestNsec(int k) {
  const std::uint32_t slots[12] = {20, 10, 40, 30, 60, 50, 80, 30, 70, 100, 90, 110};
  return slots[k] * 1'000'000;
}

inline std::vector<TestMessage> TestMessages() {
  std::vector<TestMessage> messages;
  for (int k = 0; k < 12; ++k) {
    TestMessage m;
    m.conn = static_cast<std::uint32_t>(k % 3);
    m.sec = kBaseSec;
    m.nsec = TestNsec(k);
    // Header stamps differ from the receive time (by 5 ms), except message 5's, which is zero.
    RosStamp stamp{static_cast<std::uint32_t>(100 + k), kBaseSec, m.nsec + 5'000'000, "world"};
    if (k == 5) stamp.sec = stamp.nsec = 0;
    switch (m.conn) {
      case 0:
        m.data = SerializePoseStamped(stamp, TestPosition(k), TestOrientation(k));
        break;
      case 1:
        m.data = SerializeOdometry(stamp, "base_link", TestPosition(k), TestOrientation(k));
        break;
      default:
        m.data = SerializePointCloud2(TiRadarCloud(stamp, TestRadarPoints(k)));
        break;
    }
    messages.push_back(std::move(m));
  }
  return messages;
}

inline WrittenBag TestBag(Compression compression, bool write_index = true) {
  BagLayout layout;
  layout.compression = compression;
  layout.messages_per_chunk = 4;
  layout.write_index = write_index;
  return WriteBag(TestConnections(), TestMessages(), layout);
}

}  // namespace radcal::rosbag::testing

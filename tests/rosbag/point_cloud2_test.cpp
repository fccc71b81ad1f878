#include "radcal/rosbag/point_cloud2.hpp"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "read_messages.hpp"
#include "ros_serializer.hpp"
#include "test_bags.hpp"

namespace radcal::rosbag {
namespace {

using testing::CloudMessage;
using testing::RosRadarPoint;
using testing::RosStamp;
using testing::SerializePointCloud2;
using testing::TiRadarCloud;

const Timestamp kReceive(std::int64_t{1'700'000'000} * 1'000'000'000 + 123'456'789);
const RosStamp kStamp{42, 1'700'000'000, 100'000'000, "ti_mmwave"};

Result<RadarFrame> Decode(const CloudMessage& cloud) {
  return DecodePointCloud2(SerializePointCloud2(cloud), kReceive);
}

template <typename T>
void Put(std::vector<std::uint8_t>& data, std::size_t offset, T value, bool big_endian = false) {
  auto bytes = std::bit_cast<std::array<std::uint8_t, sizeof(T)>>(value);
  if (big_endian) std::reverse(bytes.begin(), bytes.end());
  std::copy(bytes.begin(), bytes.end(), data.begin() + static_cast<std::ptrdiff_t>(offset));
}

TEST(PointCloud2, MapsRosAxesToTiAxes) {
  // ROS x (forward) is TI boresight y; ROS y (left) is -TI x (TI x points right); z is up in both.
  const std::vector<RosRadarPoint> ros = {
      {1, 0, 0, 12.5F, -0.75F},  // straight ahead
      {0, 1, 0, 3, 0.5F},        // to the left
      {0, 0, 1, 4, 0},           // above
      {2.5F, -1.25F, 0.5F, 20, 1.5F},
  };
  Result<RadarFrame> frame = Decode(TiRadarCloud(kStamp, ros));
  ASSERT_TRUE(frame.ok()) << frame.error().ToString();
  ASSERT_EQ(frame->points.size(), 4U);
  const auto expect = [&](std::size_t i, float x, float y, float z, float doppler, float snr) {
    SCOPED_TRACE("point " + std::to_string(i));
    EXPECT_EQ(frame->points[i].x_m, x);
    EXPECT_EQ(frame->points[i].y_m, y);
    EXPECT_EQ(frame->points[i].z_m, z);
    EXPECT_EQ(frame->points[i].doppler_mps, doppler);
    EXPECT_EQ(frame->points[i].snr_db, snr);
    EXPECT_EQ(frame->points[i].noise_db, 0.0F);
  };
  expect(0, 0, 1, 0, -0.75F, 12.5F);
  expect(1, -1, 0, 0, 0.5F, 3);
  expect(2, 0, 0, 1, 0, 4);
  expect(3, 1.25F, 2.5F, 0.5F, 1.5F, 20);
  EXPECT_EQ(frame->frame_number, 42U);
  EXPECT_EQ(frame->stamp.ns(), std::int64_t{1'700'000'000} * 1'000'000'000 + 100'000'000);
}

TEST(PointCloud2, ZeroHeaderStampFallsBackToTheReceiveTime) {
  Result<RadarFrame> frame = Decode(TiRadarCloud({7, 0, 0, ""}, {{1, 2, 3, 4, 5}}));
  ASSERT_TRUE(frame.ok()) << frame.error().ToString();
  EXPECT_EQ(frame->stamp, kReceive);
  EXPECT_EQ(frame->frame_number, 7U);
}

TEST(PointCloud2, ReadsTheLayoutFromTheMessage) {
  // Columns in another order and other types: velocity as "doppler" float64 first, x/y/z
  // float32 behind padding, "snr" (preferred over intensity) as int16, "noise" as uint8,
  // x with count 2 (only the first element is the point), two rows with row padding.
  CloudMessage cloud;
  cloud.stamp = kStamp;
  cloud.height = 2;
  cloud.width = 2;
  cloud.fields = {{"doppler", 0, 8, 1}, {"intensity", 8, 7, 1}, {"x", 16, 7, 2},    {"y", 24, 7, 1},
                  {"z", 28, 7, 1},      {"snr", 32, 3, 1},      {"noise", 34, 2, 1}};
  cloud.point_step = 40;
  cloud.row_step = 2 * 40 + 8;
  cloud.data.assign(2 * cloud.row_step, 0xEE);
  for (std::uint32_t row = 0; row < 2; ++row) {
    for (std::uint32_t col = 0; col < 2; ++col) {
      const std::size_t base = row * cloud.row_step + col * cloud.point_step;
      const auto k = static_cast<float>(2 * row + col);
      Put(cloud.data, base + 0, -1.0 - static_cast<double>(k));
      Put(cloud.data, base + 8, 99.0F);
      Put(cloud.data, base + 16, 10.0F + k);
      Put(cloud.data, base + 20, std::numeric_limits<float>::quiet_NaN());  // x[1], not a point
      Put(cloud.data, base + 24, 20.0F + k);
      Put(cloud.data, base + 28, 30.0F + k);
      Put(cloud.data, base + 32, static_cast<std::int16_t>(-3 - 2 * static_cast<int>(k)));
      Put(cloud.data, base + 34, static_cast<std::uint8_t>(200 + static_cast<int>(k)));
    }
  }
  Result<RadarFrame> frame = Decode(cloud);
  ASSERT_TRUE(frame.ok()) << frame.error().ToString();
  ASSERT_EQ(frame->points.size(), 4U);
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE("point " + std::to_string(i));
    const auto k = static_cast<float>(i);
    const RadarPoint& p = frame->points[i];
    EXPECT_EQ(p.x_m, -(20.0F + k));
    EXPECT_EQ(p.y_m, 10.0F + k);
    EXPECT_EQ(p.z_m, 30.0F + k);
    EXPECT_EQ(p.doppler_mps, -1.0F - k);
    EXPECT_EQ(p.snr_db, -3.0F - 2 * k);
    EXPECT_EQ(p.noise_db, 200.0F + k);
  }

  // The same cloud big-endian decodes to the same frame.
  CloudMessage big = cloud;
  big.is_bigendian = true;
  for (std::uint32_t row = 0; row < 2; ++row) {
    for (std::uint32_t col = 0; col < 2; ++col) {
      const std::size_t base = row * cloud.row_step + col * cloud.point_step;
      for (const auto& [offset, size] : {std::pair<std::size_t, std::size_t>{0, 8},
                                         {8, 4},
                                         {16, 4},
                                         {20, 4},
                                         {24, 4},
                                         {28, 4},
                                         {32, 2}}) {
        std::reverse(big.data.begin() + static_cast<std::ptrdiff_t>(base + offset),
                     big.data.begin() + static_cast<std::ptrdiff_t>(base + offset + size));
      }
    }
  }
  Result<RadarFrame> big_frame = Decode(big);
  ASSERT_TRUE(big_frame.ok()) << big_frame.error().ToString();
  EXPECT_EQ(*big_frame, *frame);
}

TEST(PointCloud2, VelocityIsPreferredOverDoppler) {
  CloudMessage cloud = TiRadarCloud(kStamp, {{1, 2, 3, 4, 5}});
  cloud.fields.push_back({"doppler", 12, 7, 1});
  Put(cloud.data, 12, -9.0F);
  Result<RadarFrame> frame = Decode(cloud);
  ASSERT_TRUE(frame.ok()) << frame.error().ToString();
  EXPECT_EQ(frame->points[0].doppler_mps, 5.0F);
}

TEST(PointCloud2, EmptyCloudIsAFrameWithoutPoints) {
  Result<RadarFrame> frame = Decode(TiRadarCloud(kStamp, {}));
  ASSERT_TRUE(frame.ok()) << frame.error().ToString();
  EXPECT_TRUE(frame->points.empty());
}

TEST(PointCloud2, NonFinitePoints) {
  CloudMessage cloud = TiRadarCloud(kStamp, {{1, 2, 3, 4, 5}, {1, 2, 3, 4, 5}, {6, 7, 8, 9, 1}});
  Put(cloud.data, 32 + 20, std::numeric_limits<float>::infinity());  // velocity of point 1
  Result<RadarFrame> dense = Decode(cloud);
  ASSERT_FALSE(dense.ok());
  EXPECT_EQ(dense.error().message,
            "sensor_msgs/PointCloud2: point 1 (row 0, column 1) has a non-finite x, y, z or "
            "velocity in a cloud marked is_dense");
  cloud.is_dense = false;
  Result<RadarFrame> sparse = Decode(cloud);
  ASSERT_TRUE(sparse.ok()) << sparse.error().ToString();
  ASSERT_EQ(sparse->points.size(), 2U);
  EXPECT_EQ(sparse->points[1].y_m, 6.0F);
}

TEST(PointCloud2, LayoutErrors) {
  const CloudMessage good = TiRadarCloud(kStamp, {{1, 2, 3, 4, 5}});
  const auto error_of = [](const CloudMessage& cloud) {
    Result<RadarFrame> frame = Decode(cloud);
    return frame.ok() ? std::string("decoded") : frame.error().message;
  };
  CloudMessage c = good;
  c.fields.pop_back();  // velocity
  EXPECT_EQ(error_of(c),
            "sensor_msgs/PointCloud2: expected a field 'velocity' (or 'doppler'), found fields "
            "[x, y, z, intensity]");
  c = good;
  c.fields.erase(c.fields.begin() + 1);
  EXPECT_EQ(error_of(c),
            "sensor_msgs/PointCloud2: expected a field 'y', found fields [x, z, intensity, "
            "velocity]");
  c = good;
  c.fields[4].offset = 30;
  EXPECT_EQ(error_of(c),
            "sensor_msgs/PointCloud2: field 'velocity' (offset 30, 1 x 4 bytes) reaches beyond "
            "point_step 32");
  c = good;
  c.fields[3].datatype = 9;
  EXPECT_EQ(error_of(c),
            "sensor_msgs/PointCloud2: field 'intensity' has datatype 9, expected 1 (int8) .. 8 "
            "(float64)");
  c = good;
  c.fields[3].name = "x";
  EXPECT_EQ(error_of(c), "sensor_msgs/PointCloud2: duplicate field 'x'");
  c = good;
  c.fields[0].count = 0;
  EXPECT_EQ(error_of(c), "sensor_msgs/PointCloud2: field 'x' has count 0");
  c = good;
  c.width = 2;
  EXPECT_EQ(error_of(c), "sensor_msgs/PointCloud2: width 2 x point_step 32 exceeds row_step 32");
  c = good;
  c.height = 2;
  EXPECT_EQ(error_of(c),
            "sensor_msgs/PointCloud2: expected height 2 x row_step 32 bytes of data, found 32");
}

TEST(PointCloud2, SerializationErrors) {
  const std::vector<std::uint8_t> good =
      SerializePointCloud2(TiRadarCloud(kStamp, {{1, 2, 3, 4, 5}}));
  for (std::size_t size = 0; size < good.size(); ++size) {
    Result<RadarFrame> frame = DecodePointCloud2(std::span(good).first(size), kReceive);
    ASSERT_FALSE(frame.ok()) << "a message cut to " << size << " bytes decoded";
    EXPECT_EQ(frame.error().code, ErrorCode::kParseError);
  }
  // Header: seq, stamp (8), frame_id "ti_mmwave" (4 + 9): height is at byte 25.
  Result<RadarFrame> cut = DecodePointCloud2(std::span(good).first(27), kReceive);
  EXPECT_EQ(cut.error().message,
            "sensor_msgs/PointCloud2: byte 25 ('height'): expected 4 bytes, found 2");

  std::vector<std::uint8_t> trailing = good;
  trailing.push_back(0);
  EXPECT_EQ(DecodePointCloud2(trailing, kReceive).error().message,
            "sensor_msgs/PointCloud2: 1 bytes follow the end of the message at byte " +
                std::to_string(good.size()));

  std::vector<std::uint8_t> many_fields = good;
  many_fields[36] = 0xFF;  // the top byte of the field count (bytes 33..36): 0xFF000005
  EXPECT_EQ(DecodePointCloud2(many_fields, kReceive).error().message,
            "sensor_msgs/PointCloud2: byte 33 ('fields'): 4278190085 elements of at least 13 "
            "bytes cannot fit in the " +
                std::to_string(good.size() - 37) + " bytes that remain");

  std::vector<std::uint8_t> bad_bool = good;
  bad_bool.back() = 2;
  EXPECT_EQ(DecodePointCloud2(bad_bool, kReceive).error().message,
            "sensor_msgs/PointCloud2: byte " + std::to_string(good.size() - 1) +
                " ('is_dense'): expected a bool 0 or 1, found 2");
}

TEST(PointCloud2, BagMessageOfAnotherTypeIsRejected) {
  const testing::WrittenBag written = testing::TestBag(Compression::kNone);
  Result<Bag> bag = Bag::Parse(written.bytes, "test.bag");
  ASSERT_TRUE(bag.ok()) << bag.error().ToString();
  const testing::OwnedMessage pose =
      testing::AllMessages(*bag, MessageOrder::kFile, {testing::kPoseTopic}).front();
  Result<RadarFrame> frame = DecodePointCloud2(pose.view());
  ASSERT_FALSE(frame.ok());
  EXPECT_EQ(frame.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(frame.error().message,
            "topic /camera/pose (geometry_msgs/PoseStamped), message record at uncompressed byte " +
                std::to_string(pose.offset_in_chunk) + " of the chunk at byte " +
                std::to_string(written.chunk_offsets[0]) +
                ": expected a sensor_msgs/PointCloud2 message, found geometry_msgs/PoseStamped");

  // Right type name, another definition.
  std::vector<testing::TestConnection> connections = testing::TestConnections();
  connections[2].md5sum = "00000000000000000000000000000000";
  Result<Bag> other =
      Bag::Parse(testing::WriteBag(connections, testing::TestMessages(), {}).bytes, "other.bag");
  ASSERT_TRUE(other.ok()) << other.error().ToString();
  Result<RadarFrame> unsupported = DecodePointCloud2(
      testing::AllMessages(*other, MessageOrder::kFile, {testing::kRadarTopic}).front().view());
  ASSERT_FALSE(unsupported.ok());
  EXPECT_EQ(unsupported.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(unsupported.error().message.find(
                ": md5sum 00000000000000000000000000000000 of sensor_msgs/PointCloud2 differs "
                "from 1158d486dd51d683ce2f1be655c3c181, the definition this decoder reads"),
            std::string::npos)
      << unsupported.error().message;
}

TEST(PointCloud2, ReadRadarScansDecodesATopicInTimeOrder) {
  for (const Compression compression : {Compression::kNone, Compression::kBz2, Compression::kLz4}) {
    SCOPED_TRACE(ToString(compression));
    Result<Bag> bag = Bag::Parse(testing::TestBag(compression).bytes, "test.bag");
    ASSERT_TRUE(bag.ok()) << bag.error().ToString();
    Result<std::vector<RadarFrame>> scans = ReadRadarScans(*bag, testing::kRadarTopic);
    ASSERT_TRUE(scans.ok()) << scans.error().ToString();
    // Radar messages are k = 2, 5, 8, 11; message 5 has a zero header stamp.
    const std::vector<int> ks = {2, 5, 8, 11};
    ASSERT_EQ(scans->size(), ks.size());
    for (std::size_t i = 0; i < ks.size(); ++i) {
      const int k = ks[i];
      const RadarFrame& frame = (*scans)[i];
      EXPECT_EQ(frame.frame_number, static_cast<std::uint32_t>(100 + k));
      const std::int64_t receive_ns =
          std::int64_t{testing::kBaseSec} * 1'000'000'000 + testing::TestNsec(k);
      EXPECT_EQ(frame.stamp.ns(), k == 5 ? receive_ns : receive_ns + 5'000'000);
      const std::vector<RosRadarPoint> ros = testing::TestRadarPoints(k);
      ASSERT_EQ(frame.points.size(), ros.size());
      for (std::size_t j = 0; j < ros.size(); ++j) {
        EXPECT_EQ(frame.points[j].x_m, -ros[j].y);
        EXPECT_EQ(frame.points[j].y_m, ros[j].x);
        EXPECT_EQ(frame.points[j].z_m, ros[j].z);
        EXPECT_EQ(frame.points[j].doppler_mps, ros[j].velocity);
        EXPECT_EQ(frame.points[j].snr_db, ros[j].intensity);
      }
    }
    Result<std::vector<RadarFrame>> missing = ReadRadarScans(*bag, "/ti_mmwave/radar_scan_pcl");
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
    EXPECT_EQ(missing.error().message,
              "test.bag: no topic /ti_mmwave/radar_scan_pcl in the bag, its topics are "
              "[/camera/pose, /odom, /radar]");
    Result<std::vector<RadarFrame>> odometry = ReadRadarScans(*bag, testing::kOdometryTopic);
    ASSERT_FALSE(odometry.ok());
    EXPECT_EQ(odometry.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(odometry.error().message,
              "test.bag: topic /odom carries nav_msgs/Odometry, expected sensor_msgs/PointCloud2");
  }
}

}  // namespace
}  // namespace radcal::rosbag

// The real sample bag (rosbag/iwr6843aop_imu_demo.bag of the test data, facts in its README):
// a handheld IWR6843AOP + IMU rig recorded with ti_mmwave_rospkg.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "../support/test_data.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/point_cloud2.hpp"
#include "radcal/rosbag/radar_scan_reader.hpp"
#include "read_messages.hpp"

namespace radcal::rosbag {
namespace {

const std::string kSampleBag =
    radcal::testing::TestDataPath("rosbag/iwr6843aop_imu_demo.bag").string();
const std::string kRadarTopic = "/ti_mmwave/radar_scan_pcl";

class SampleBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!radcal::testing::HasTestData()) return;
    Result<Bag> bag = Bag::Open(kSampleBag);
    ASSERT_TRUE(bag.ok()) << bag.error().ToString();
    bag_ = new Bag(std::move(*bag));
  }
  static void TearDownTestSuite() {
    delete bag_;
    bag_ = nullptr;
  }
  void SetUp() override { RADCAL_SKIP_WITHOUT_TEST_DATA(); }
  static const Bag& bag() { return *bag_; }

 private:
  static Bag* bag_;
};
Bag* SampleBag::bag_ = nullptr;

TEST_F(SampleBag, HasTheConnectionsOfItsReadme) {
  std::vector<std::pair<std::string, std::string>> topics_and_types;
  for (const Connection& c : bag().connections()) topics_and_types.emplace_back(c.topic, c.type);
  std::sort(topics_and_types.begin(), topics_and_types.end());
  EXPECT_EQ(topics_and_types, (std::vector<std::pair<std::string, std::string>>{
                                  {"/sensor_platform/baro", "sensor_msgs/FluidPressure"},
                                  {"/sensor_platform/imu", "sensor_msgs/Imu"},
                                  {"/sensor_platform/radar_right/trigger", "std_msgs/Header"},
                                  {"/ti_mmwave/radar_scan_pcl", "sensor_msgs/PointCloud2"},
                              }));
  for (const Connection& c : bag().connections()) {
    if (c.topic == kRadarTopic) {
      EXPECT_EQ(c.md5sum, kPointCloud2Md5sum);
    }
  }
}

TEST_F(SampleBag, ChunksAreUncompressed) {
  // The sample stores its 5 chunks uncompressed: bz2 and lz4 are exercised by written bags.
  ASSERT_EQ(bag().chunks().size(), 5U);
  for (const ChunkSummary& chunk : bag().chunks()) {
    EXPECT_EQ(chunk.compression, Compression::kNone);
    EXPECT_EQ(chunk.stored_bytes, chunk.uncompressed_bytes);
  }
}

TEST_F(SampleBag, RadarTopicDecodesTo412ScansAnd17872Points) {
  Result<std::vector<RadarFrame>> scans = ReadRadarScans(bag(), kRadarTopic);
  ASSERT_TRUE(scans.ok()) << scans.error().ToString();
  ASSERT_EQ(scans->size(), 412U);
  std::size_t points = 0;
  float min_velocity = 0;
  float max_velocity = 0;
  bool all_ahead = true;
  for (const RadarFrame& scan : *scans) {
    points += scan.points.size();
    for (const RadarPoint& p : scan.points) {
      min_velocity = std::min(min_velocity, p.doppler_mps);
      max_velocity = std::max(max_velocity, p.doppler_mps);
      // After the ROS -> TI mapping, boresight is +y: every detection lies in front.
      all_ahead = all_ahead && p.y_m > 0;
    }
  }
  EXPECT_EQ(points, 17'872U);
  // The README rounds the velocity range to -2.87 .. +1.50 m/s (two decimals).
  EXPECT_GE(min_velocity, -2.875F);
  EXPECT_LT(min_velocity, -2.865F);
  EXPECT_GE(max_velocity, 1.495F);
  EXPECT_LT(max_velocity, 1.505F);
  EXPECT_TRUE(all_ahead);
}

TEST_F(SampleBag, ScanStampsAreMonotonicAtTheNominalRate) {
  Result<std::vector<RadarFrame>> scans = ReadRadarScans(bag(), kRadarTopic);
  ASSERT_TRUE(scans.ok()) << scans.error().ToString();
  // ti_mmwave_rospkg leaves header.stamp zero here, so every stamp is the bag's receive time.
  const std::vector<testing::OwnedMessage> messages =
      testing::AllMessages(bag(), MessageOrder::kTime, {kRadarTopic});
  ASSERT_EQ(messages.size(), scans->size());
  for (std::size_t i = 0; i < scans->size(); ++i) {
    EXPECT_EQ((*scans)[i].stamp, messages[i].receive_time);
    if (i == 0) continue;
    // Nominal 10 Hz (calib.yaml): consecutive scans 90..110 ms apart, numbered consecutively.
    const double dt_s = ToSeconds((*scans)[i].stamp - (*scans)[i - 1].stamp);
    EXPECT_GT(dt_s, 0.090) << "scan " << i;
    EXPECT_LT(dt_s, 0.110) << "scan " << i;
    EXPECT_EQ((*scans)[i].frame_number, (*scans)[i - 1].frame_number + 1) << "scan " << i;
  }
}

TEST_F(SampleBag, TimeOrderIsAPermutationOfFileOrder) {
  const std::vector<testing::OwnedMessage> by_file =
      testing::AllMessages(bag(), MessageOrder::kFile);
  const std::vector<testing::OwnedMessage> by_time =
      testing::AllMessages(bag(), MessageOrder::kTime);
  ASSERT_EQ(by_file.size(), by_time.size());
  EXPECT_EQ(by_file.size(), bag().message_count());
  EXPECT_TRUE(std::is_sorted(by_time.begin(), by_time.end(),
                             [](const testing::OwnedMessage& a, const testing::OwnedMessage& b) {
                               return a.receive_time < b.receive_time;
                             }));
  const auto position = [](const testing::OwnedMessage& m) {
    return std::pair(m.chunk_offset, m.offset_in_chunk);
  };
  std::vector<std::pair<std::uint64_t, std::uint64_t>> file_positions;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> time_positions;
  for (const testing::OwnedMessage& m : by_file) file_positions.push_back(position(m));
  for (const testing::OwnedMessage& m : by_time) time_positions.push_back(position(m));
  std::sort(time_positions.begin(), time_positions.end());
  EXPECT_EQ(file_positions, time_positions);
}

// FNV-1a over the bytes of each scan's stamp, frame number and point fields, in delivery order.
class ScanDigest {
 public:
  void Add(const RadarFrame& scan) {
    const std::int64_t stamp_ns = scan.stamp.ns();
    const std::uint64_t frame_number = scan.frame_number;
    Mix(&stamp_ns, sizeof(stamp_ns));
    Mix(&frame_number, sizeof(frame_number));
    for (const RadarPoint& p : scan.points) {
      const float fields[6] = {p.x_m, p.y_m, p.z_m, p.doppler_mps, p.snr_db, p.noise_db};
      Mix(fields, sizeof(fields));
    }
  }
  std::uint64_t value() const { return hash_; }

 private:
  void Mix(const void* data, std::size_t size) {
    unsigned char bytes[64];
    std::memcpy(bytes, data, size);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 1099511628211ULL;
    }
  }
  std::uint64_t hash_ = 14695981039346656037ULL;
};

TEST_F(SampleBag, StreamedScansAreExactlyThoseOfTheWholeFileReader) {
  // Recorded from the reader that held the whole file and sorted every message before this one
  // streamed the bag: the same scans, in the same order, to the last bit.
  constexpr std::size_t kScans = 412;
  constexpr std::size_t kPoints = 17'872;
  constexpr std::int64_t kFirstStampNs = 1'632'233'878'936'484'083;
  constexpr std::int64_t kLastStampNs = 1'632'233'919'084'240'789;
  constexpr std::uint64_t kDigest = 16'030'124'676'328'193'304ULL;

  std::size_t largest_chunk = 0;
  for (const ChunkSummary& chunk : bag().chunks()) {
    largest_chunk = std::max<std::size_t>(largest_chunk, chunk.uncompressed_bytes);
  }
  Result<RadarScanReader> reader = RadarScanReader::Open(bag(), kRadarTopic);
  ASSERT_TRUE(reader.ok()) << reader.error().ToString();
  std::vector<Timestamp> stamps;
  std::size_t points = 0;
  std::size_t most_buffered = 0;
  ScanDigest digest;
  while (true) {
    Result<std::optional<RadarFrame>> scan = reader->Next();
    ASSERT_TRUE(scan.ok()) << scan.error().ToString();
    if (!*scan) break;
    // Never more than the chunks meeting at a boundary, whatever the length of the bag.
    most_buffered = std::max(most_buffered, reader->buffered_bytes());
    ASSERT_LE(reader->buffered_bytes(), 2 * largest_chunk) << "scan " << stamps.size();
    stamps.push_back((*scan)->stamp);
    points += (*scan)->points.size();
    digest.Add(**scan);
  }
  EXPECT_TRUE(reader->at_end());
  ASSERT_EQ(stamps.size(), kScans);
  EXPECT_EQ(points, kPoints);
  EXPECT_EQ(stamps.front().ns(), kFirstStampNs);
  EXPECT_EQ(stamps.back().ns(), kLastStampNs);
  EXPECT_EQ(digest.value(), kDigest);
  EXPECT_GT(most_buffered, 0U);  // the file's chunks were really read, not held by the Bag

  // The collecting form returns the same scans.
  Result<std::vector<RadarFrame>> all = ReadRadarScans(bag(), kRadarTopic);
  ASSERT_TRUE(all.ok()) << all.error().ToString();
  ScanDigest again;
  for (const RadarFrame& scan : *all) again.Add(scan);
  EXPECT_EQ(again.value(), kDigest);
}

TEST_F(SampleBag, ImuRunsAtAbout200Hz) {
  const std::vector<testing::OwnedMessage> imu =
      testing::AllMessages(bag(), MessageOrder::kTime, {"/sensor_platform/imu"});
  ASSERT_GT(imu.size(), 2U);
  const double rate_hz = static_cast<double>(imu.size() - 1) /
                         ToSeconds(imu.back().receive_time - imu.front().receive_time);
  EXPECT_GT(rate_hz, 190.0);
  EXPECT_LT(rate_hz, 210.0);
}

}  // namespace
}  // namespace radcal::rosbag

// RosSerializer: builds ROS1-serialized messages byte by byte for the tests, written from the
// message definitions (little-endian scalars, u32-prefixed strings and arrays), independently of
// the decoders under test.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <bit>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace radcal::rosbag::testing {

class RosSerializer {
 public:
  template <typename T>
  RosSerializer& Put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    const auto bytes = std::bit_cast<std::array<std::uint8_t, sizeof(T)>>(value);
    static_assert(std::endian::native == std::endian::little, "tests assume a little-endian host");
    bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
    return *this;
  }
  RosSerializer& String(std::string_view text) {
    Put(static_cast<std::uint32_t>(text.size()));
    bytes_.insert(bytes_.end(), text.begin(), text.end());
    return *this;
  }
  RosSerializer& Raw(std::span<const std::uint8_t> bytes) {
    bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
    return *this;
  }
  RosSerializer& Header(std::uint32_t seq, std::uint32_t sec, std::uint32_t nsec,
                        std::string_view frame_id) {
    return Put(seq).Put(sec).Put(nsec).String(frame_id);
  }
  std::vector<std::uint8_t> Take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

struct RosStamp {
  std::uint32_t seq = 0;
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;
  std::string frame_id;
};

inline void PutPose(RosSerializer& out, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  out.Put(p.x()).Put(p.y()).Put(p.z()).Put(q.x()).Put(q.y()).Put(q.z()).Put(q.w());
}

/// geometry_msgs/PoseStamped: Header header, Pose pose.
inline std::vector<std::uint8_t> SerializePoseStamped(const RosStamp& stamp,
                                                      const Eigen::Vector3d& p,
                                                      const Eigen::Quaterniond& q) {
  RosSerializer out;
  out.Header(stamp.seq, stamp.sec, stamp.nsec, stamp.frame_id);
  PutPose(out, p, q);
  return out.Take();
}

/// nav_msgs/Odometry: Header header, string child_frame_id, PoseWithCovariance pose (Pose,
/// float64[36]), TwistWithCovariance twist (Vector3 linear, Vector3 angular, float64[36]).
/// The covariances and the twist are filled with distinct values the decoder must skip.
inline std::vector<std::uint8_t> SerializeOdometry(const RosStamp& stamp,
                                                   std::string_view child_frame_id,
                                                   const Eigen::Vector3d& p,
                                                   const Eigen::Quaterniond& q) {
  RosSerializer out;
  out.Header(stamp.seq, stamp.sec, stamp.nsec, stamp.frame_id).String(child_frame_id);
  PutPose(out, p, q);
  for (int i = 0; i < 36; ++i) out.Put(0.01 * i);
  for (int i = 0; i < 6; ++i) out.Put(-1.5 * i);
  for (int i = 0; i < 36; ++i) out.Put(100.0 + i);
  return out.Take();
}

struct CloudField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 7;  // FLOAT32
  std::uint32_t count = 1;
};

struct CloudMessage {
  RosStamp stamp;
  std::uint32_t height = 1;
  std::uint32_t width = 0;
  std::vector<CloudField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = true;
};

/// sensor_msgs/PointCloud2.
inline std::vector<std::uint8_t> SerializePointCloud2(const CloudMessage& cloud) {
  RosSerializer out;
  out.Header(cloud.stamp.seq, cloud.stamp.sec, cloud.stamp.nsec, cloud.stamp.frame_id);
  out.Put(cloud.height).Put(cloud.width).Put(static_cast<std::uint32_t>(cloud.fields.size()));
  for (const CloudField& field : cloud.fields) {
    out.String(field.name).Put(field.offset).Put(field.datatype).Put(field.count);
  }
  out.Put(static_cast<std::uint8_t>(cloud.is_bigendian ? 1 : 0));
  out.Put(cloud.point_step).Put(cloud.row_step);
  out.Put(static_cast<std::uint32_t>(cloud.data.size())).Raw(cloud.data);
  out.Put(static_cast<std::uint8_t>(cloud.is_dense ? 1 : 0));
  return out.Take();
}

/// One point in ROS axes with the columns ti_mmwave_rospkg publishes.
struct RosRadarPoint {
  float x = 0;
  float y = 0;
  float z = 0;
  float intensity = 0;
  float velocity = 0;
};

/// The layout of the sample bag: x, y, z at 0, 4, 8, intensity at 16, velocity at 20, all
/// float32, point_step 32, one row.
inline CloudMessage TiRadarCloud(const RosStamp& stamp, const std::vector<RosRadarPoint>& points) {
  CloudMessage cloud;
  cloud.stamp = stamp;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.fields = {{"x", 0}, {"y", 4}, {"z", 8}, {"intensity", 16}, {"velocity", 20}};
  cloud.point_step = 32;
  cloud.row_step = 32 * cloud.width;
  cloud.data.assign(cloud.row_step, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::array<float, 6> values = {points[i].x, points[i].y,         points[i].z,
                                         0.0F,        points[i].intensity, points[i].velocity};
    for (std::size_t k = 0; k < values.size(); ++k) {
      const auto bytes = std::bit_cast<std::array<std::uint8_t, 4>>(values[k]);
      std::copy(bytes.begin(), bytes.end(), cloud.data.begin() + 32 * i + 4 * k);
    }
  }
  return cloud;
}

}  // namespace radcal::rosbag::testing

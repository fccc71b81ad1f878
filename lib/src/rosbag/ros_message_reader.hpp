// Sequential reader of one ROS1-serialized message.
//
// ROS1 serialization is the fields of the message definition in order, little-endian, without
// padding or tags: fixed-size scalars as they are, `time` as u32 seconds + u32 nanoseconds,
// strings and variable-length arrays as a u32 element count followed by the elements, fixed
// arrays (float64[36]) as their elements only. The reader checks every length against what
// remains before it reads, so a corrupt count cannot make it allocate or read out of bounds. The
// first failure sticks: later reads return zeros and error() names the field, its byte offset
// and what was missing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "little_endian.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/rosbag/bag_message.hpp"

namespace radcal::rosbag::internal {

/// std_msgs/Header.
struct RosHeader {
  std::uint32_t seq = 0;
  Timestamp stamp;
  bool stamp_is_zero = true;
  std::string frame_id;
};

class RosMessageReader {
 public:
  RosMessageReader(std::span<const std::uint8_t> data, std::string_view type)
      : data_(data), type_(type) {}

  template <typename T>
  T Read(std::string_view field) {
    if (!Need(field, sizeof(T))) return T{};
    const T value = LoadLittleEndian<T>(data_.data() + position_);
    position_ += sizeof(T);
    return value;
  }

  /// A ROS bool: one byte, 0 or 1 (anything else means the layout is not what we think).
  bool Bool(std::string_view field);

  std::string String(std::string_view field);

  /// The u32 element count of a variable-length array whose elements take at least
  /// `min_element_bytes` each; fails when that many elements cannot fit in what remains.
  std::uint32_t ArrayLength(std::string_view field, std::size_t min_element_bytes);

  /// `count` raw bytes.
  std::span<const std::uint8_t> Bytes(std::string_view field, std::size_t count);

  /// ros::Time; nanoseconds must be below 1e9.
  Timestamp Time(std::string_view field, bool* is_zero);

  RosHeader Header();

  /// Fails unless every byte has been read.
  void ExpectEnd();

  /// Records a failure found by the decoder itself (a value out of range).
  void Fail(std::string message);

  bool ok() const { return error_.empty(); }
  /// "sensor_msgs/PointCloud2: byte 20 ('height'): expected 4 bytes, found 2".
  Error error() const { return Error{ErrorCode::kParseError, error_}; }

 private:
  bool Need(std::string_view field, std::size_t count);

  std::span<const std::uint8_t> data_;
  std::string_view type_;
  std::size_t position_ = 0;
  std::string error_;
};

/// kInvalidArgument when the message's connection has another type, kUnsupported when the type
/// matches but its md5sum does not (another definition of it, another layout).
Status CheckMessageType(const BagMessage& message, std::string_view type, std::string_view md5sum);

/// The decoder's error with DescribeMessage(message) in front.
Error InMessage(const BagMessage& message, const Error& error);

}  // namespace radcal::rosbag::internal

// Connection: what a ROS1 bag knows about one stream of messages.
//
// A recorder opens one connection per (topic, publisher) it subscribes to and writes a connection
// record before the first message of it; every message record names its connection by a 32-bit
// id. The connection carries the message type ("sensor_msgs/PointCloud2"), the md5sum of the
// type's full definition (ROS computes it from the definition text with nested types replaced by
// their own md5sums, so equal md5sums mean byte-compatible serializations) and the definition text
// itself. Decoders check type and md5sum before they read a single field.
#pragma once

#include <cstdint>
#include <string>

namespace radcal::rosbag {

struct Connection {
  /// The id that message records refer to (unique within one bag).
  std::uint32_t id = 0;
  /// Topic as recorded (the record header's `topic` field).
  std::string topic;
  /// ROS message type, "package/Name".
  std::string type;
  /// 32 lower-case hex digits.
  std::string md5sum;
  /// The full message definition text (the `message_definition` field).
  std::string message_definition;
  /// Publisher node name; empty when the bag does not record it.
  std::string callerid;
  /// The topic was latched ("latching=1").
  bool latching = false;

  friend bool operator==(const Connection&, const Connection&) = default;
};

}  // namespace radcal::rosbag

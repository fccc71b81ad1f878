// BagMessage: one message of a ROS1 bag, not yet decoded.
//
// A message record holds the connection it belongs to, the time at which the recorder received
// it (ros::Time: 32-bit seconds and nanoseconds since the Unix epoch, on the recording host's
// clock) and the message serialized in the ROS1 wire format. Message headers often carry their
// own stamp (header.stamp, set by the driver); the receive time is the fallback when that stamp
// is zero. A BagMessage is a view into the BagMessageReader that produced it: its data stays
// valid until the reader's next message (the reader holds only the chunks being read), its
// connection as long as the reader or its Bag lives.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "radcal/core/time.hpp"
#include "radcal/rosbag/connection.hpp"

namespace radcal::rosbag {

struct BagMessage {
  const Connection* connection = nullptr;
  /// Receive time written by the recorder (the record's `time` field).
  Timestamp receive_time;
  /// The serialized message.
  std::span<const std::uint8_t> data;
  /// Where the record is: the chunk record's byte offset in the file, and the record's byte
  /// offset within the chunk's uncompressed data.
  std::uint64_t chunk_offset = 0;
  std::uint64_t offset_in_chunk = 0;
};

/// "topic /x (sensor_msgs/PointCloud2), message record at uncompressed byte M of the chunk at
/// byte C": for error messages of decoders.
std::string DescribeMessage(const BagMessage& message);

}  // namespace radcal::rosbag

// ChunkSummary: one chunk of a ROS1 bag as the reader found it.
//
// A bag stores its connection and message records in chunks (rosbag record starts a new one
// every 768 KiB by default), each compressed as a whole with `none`, `bz2` or `lz4`. The `lz4`
// of ROS (roslz4) is the standard LZ4 frame format (magic 0x184D2204, independent blocks, a
// content checksum), so liblz4's frame API reads it. The summaries come from the bag's index: a
// caller sees what a file is made of, and a reader picks the chunks it needs, without reading
// the chunks themselves.
#pragma once

#include <cstddef>
#include <cstdint>

#include "radcal/core/time.hpp"

namespace radcal::rosbag {

enum class Compression { kNone, kBz2, kLz4 };

/// The name a bag writes into the chunk's `compression` field: "none", "bz2", "lz4".
const char* ToString(Compression compression);

struct ChunkSummary {
  /// Byte offset of the chunk record in the file.
  std::uint64_t file_offset = 0;
  Compression compression = Compression::kNone;
  /// Size of the chunk's data as stored in the file.
  std::uint64_t stored_bytes = 0;
  /// Size after decompression (the `size` field; checked against what decompression produced).
  std::uint64_t uncompressed_bytes = 0;
  std::size_t message_count = 0;
  /// Earliest and latest receive time of its messages (from the bag's index, checked when the
  /// chunk is read; both zero for a chunk without messages).
  Timestamp start_time;
  Timestamp end_time;
};

}  // namespace radcal::rosbag

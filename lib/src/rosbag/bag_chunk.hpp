// One chunk of a bag: its record header (what the index needs) and its contents (decompressed
// and parsed when its messages are wanted).
//
// A chunk holds connection and message data records. Reading one allocates its uncompressed
// size (bounded by BagOptions::max_chunk_bytes, and by what the stream really expands to), so
// that a reader walking a bag chunk by chunk needs about one chunk of memory, whatever the size
// of the file. The records that follow a chunk in the file, up to the next chunk, are its index
// data records (one per connection with messages in it); they are checked against the chunk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "bag_record.hpp"
#include "connection_table.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/chunk_summary.hpp"

namespace radcal::rosbag::internal {

/// Messages per connection id.
using ConnectionCounts = std::map<std::uint32_t, std::size_t>;

/// "0: 2, 1: 1", or "none".
std::string FormatCounts(const ConnectionCounts& counts);

/// The chunk's record header checked (compression, size): the summary without message counts or
/// times. `record` is the chunk record, its data read or not.
Result<ChunkSummary> ParseChunkHeader(const Region& file, const Record& record,
                                      const BagOptions& options);

struct ChunkMessage {
  std::uint32_t conn = 0;
  Timestamp receive_time;
  std::span<const std::uint8_t> data;
  std::uint64_t offset_in_chunk = 0;
};

struct ChunkContents {
  /// With message_count, start_time and end_time of what the chunk really holds.
  ChunkSummary summary;
  /// The uncompressed data when it had to be read or decompressed (empty when it is a view of a
  /// bag in memory); the messages point into it, or into the bag's memory.
  std::vector<std::uint8_t> storage;
  std::vector<ChunkMessage> messages;  // in file order
  ConnectionCounts counts;
  /// File offset after the chunk record: where its index data records start.
  std::uint64_t end = 0;
};

/// How a chunk's connection records meet the connections known so far.
enum class ConnectionRecords {
  kDefine,             // a bag read front to back: each record defines or repeats a connection
  kCheckAgainstIndex,  // the index already holds every connection: each record must agree
};

/// Reads, decompresses and parses the chunk record at `offset`. Every message must belong to a
/// connection that `connections` holds once the records before it are taken in.
Result<ChunkContents> ReadChunk(const Region& file, std::uint64_t offset, const BagOptions& options,
                                ConnectionTable& connections, ConnectionRecords mode);

/// Checks an index data record against the chunk it follows (at `chunk_offset`, holding
/// `counts`).
Status CheckIndexData(const Region& file, const Record& record, std::uint64_t chunk_offset,
                      const ConnectionCounts& counts);

}  // namespace radcal::rosbag::internal

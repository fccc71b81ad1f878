// Bag: a ROS1 bag file (format 2.0), read whole and checked, then queried for its messages.
//
// The format (ROS wiki "Bags/Format/2.0"): the line "#ROSBAG V2.0\n", then records. A record is
// {u32 header_len, header, u32 data_len, data}; the header is a list of {u32 field_len,
// "name=value"} fields, `op` (one byte) says what the record is:
//   0x03 bag header   index_pos (u64), conn_count, chunk_count (u32); data is padding
//   0x05 chunk        compression ("none" | "bz2" | "lz4"), size (u32, uncompressed); data is the
//                     compressed concatenation of connection and message data records
//   0x07 connection   conn (u32), topic; data is a header-style field list: topic, type, md5sum,
//                     message_definition, optionally callerid and latching
//   0x02 message data conn (u32), time (u32 sec, u32 nsec); data is the serialized message
//   0x04 index data   ver (=1), conn, count; data is count x {u32 sec, u32 nsec, u32 offset}
//   0x06 chunk info   ver (=1), chunk_pos (u64), start_time, end_time, count; data is count x
//                     {u32 conn, u32 message count}
// rosbag writes: magic, bag header (padded to 4096 bytes), then per chunk the chunk record and
// one index data record per connection in it, then at index_pos the connection records again and
// one chunk info record per chunk.
//
// The reader walks every record in file order, without trusting the index: all of the file is
// checked, and a bag whose index was never written (index_pos = 0, a recording that was not
// closed) still reads as far as its records are complete. It is strict, because a silently
// misread bag yields a confident wrong calibration. Every violation ends reading with an error
// "source: byte N: expected ..., found ..." (inside a chunk: "source: chunk at byte C (lz4),
// uncompressed byte M: ..."). Checked: the magic, every length against what remains of the
// file or chunk, the fields each op requires and their sizes, nanoseconds below 1e9, unknown ops
// and compressions, the decompressed size against the `size` field, connection records that
// contradict each other, messages of undefined connections, and, when the bag has an index, the
// bag header's counts, index_pos, each index data record's count and each chunk info record's
// chunk_pos and per-connection counts against the chunks' contents.
//
// Memory: the file is held in memory, uncompressed chunks are used in place, compressed ones are
// decompressed once. Allocation follows the bytes that really exist: record lengths are checked
// against the file size before anything is read, and decompression grows its buffer with the
// output it actually produces (never up front from the declared `size`), stopping at the
// declared size and at BagOptions::max_chunk_bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/rosbag/bag_message.hpp"
#include "radcal/rosbag/chunk_summary.hpp"
#include "radcal/rosbag/connection.hpp"

namespace radcal::rosbag {

struct BagOptions {
  /// Largest uncompressed size a bz2 or lz4 chunk may declare (an uncompressed chunk is bounded
  /// by the file already). rosbag's chunks are 768 KiB unless one message is larger; 1 GiB
  /// leaves room for huge messages while a hostile stream cannot make the reader allocate more.
  std::uint64_t max_chunk_bytes = std::uint64_t{1} << 30;
};

enum class MessageOrder {
  kFile,  // as stored: chunk by chunk, each chunk in recording order
  kTime,  // by receive time; equal times keep file order (as rosbag play does)
};

class Bag {
 public:
  /// Reads and checks a bag file. Errors: kNotFound / kIoError for the file, kParseError for
  /// malformed contents, kUnsupported for a valid bag this reader cannot handle (format 1.x, an
  /// unknown compression).
  static Result<Bag> Open(const std::filesystem::path& path, const BagOptions& options = {});

  /// The same from bytes in memory; `source_name` names them in error messages.
  static Result<Bag> Parse(std::vector<std::uint8_t> bytes, std::string source_name,
                           const BagOptions& options = {});

  Bag(Bag&&) noexcept = default;
  Bag& operator=(Bag&&) noexcept = default;
  // A copy would hold messages that point into the original's buffers.
  Bag(const Bag&) = delete;
  Bag& operator=(const Bag&) = delete;
  ~Bag() = default;

  const std::string& source_name() const { return source_name_; }
  /// Connections ordered by id.
  const std::vector<Connection>& connections() const { return connections_; }
  const std::vector<ChunkSummary>& chunks() const { return chunks_; }
  std::size_t message_count() const { return records_.size(); }

  /// Distinct topics, sorted.
  std::vector<std::string> Topics() const;

  /// Messages on the given topics (all topics when `topics` is empty), in the given order.
  std::vector<BagMessage> Messages(MessageOrder order,
                                   const std::vector<std::string>& topics = {}) const;

 private:
  struct MessageRecord {
    std::size_t connection_index = 0;
    Timestamp receive_time;
    std::span<const std::uint8_t> data;
    std::uint64_t chunk_offset = 0;
    std::uint64_t offset_in_chunk = 0;
  };
  friend class BagParser;

  Bag() = default;

  std::string source_name_;
  std::vector<std::uint8_t> file_bytes_;
  // Decompressed chunks; a moved vector keeps its heap buffer, so spans into it stay valid.
  std::vector<std::vector<std::uint8_t>> decompressed_chunks_;
  std::vector<Connection> connections_;
  std::vector<ChunkSummary> chunks_;
  std::vector<MessageRecord> records_;
};

}  // namespace radcal::rosbag

// Bag: a ROS1 bag file (format 2.0): its connections and chunks from the index, its messages
// streamed chunk by chunk.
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
// Reading streams: Open reads the magic, the bag header and the index (the connection and chunk
// info records at index_pos), and the chunks' record headers, nothing more. Messages are then
// read chunk by chunk through a BagMessageReader (bag_message_reader.hpp), which decompresses
// one chunk at a time and holds only the chunks whose messages are due, so an hour of recording
// needs about one chunk of memory. A bag without a usable index (index_pos = 0: a recording that
// was never closed; index_pos beyond the end: a file cut short; a damaged index) is walked front
// to back once at Open instead, one chunk at a time, to learn its connections and its chunks'
// time ranges; reading it stops at the first damage, which Bag::damage() keeps and the reader
// returns after the last message it could read.
//
// The reader is strict, because a silently misread bag yields a confident wrong calibration.
// Every violation is an error "source: byte N: expected ..., found ..." (inside a chunk:
// "source: chunk at byte C (lz4), uncompressed byte M: ..."). Checked: the magic, every length
// against what remains of the file or chunk, the fields each op requires and their sizes,
// nanoseconds below 1e9, unknown ops and compressions, the decompressed size against the `size`
// field, connection records that contradict each other, messages of undefined connections, the
// bag header's counts against the index, each chunk info record's chunk_pos, per-connection
// counts and time range against the chunk it names, and each index data record's count against
// its chunk. What the index describes is checked when the chunk is read: a chunk a reader skips
// (no message on its topics) is not looked at.
//
// Memory: allocation follows the bytes that really exist: record lengths are checked against
// the file size before anything is read, and decompression grows its buffer with the output it
// actually produces (never up front from the declared `size`), stopping at the declared size and
// at BagOptions::max_chunk_bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/rosbag/bag_message.hpp"
#include "radcal/rosbag/bag_message_reader.hpp"
#include "radcal/rosbag/chunk_summary.hpp"
#include "radcal/rosbag/connection.hpp"

namespace radcal::rosbag {

struct BagOptions {
  /// Largest uncompressed size a bz2 or lz4 chunk may declare (an uncompressed chunk is bounded
  /// by the file already). rosbag's chunks are 768 KiB unless one message is larger; 1 GiB
  /// leaves room for huge messages while a hostile stream cannot make the reader allocate more.
  std::uint64_t max_chunk_bytes = std::uint64_t{1} << 30;
};

namespace internal {
struct BagCatalog;
}

/// A handle on an open bag: copies share the file and what Open read of it.
class Bag {
 public:
  /// Opens a bag file and reads its index. Errors: kNotFound / kIoError for the file,
  /// kParseError for a file that is no bag or whose bag header is damaged, kUnsupported for a
  /// valid bag this reader cannot handle (format 1.x, an unknown compression). Damage after the
  /// bag header is no error here: see damage().
  static Result<Bag> Open(const std::filesystem::path& path, const BagOptions& options = {});

  /// The same from bytes in memory; `source_name` names them in error messages.
  static Result<Bag> Parse(std::vector<std::uint8_t> bytes, std::string source_name,
                           const BagOptions& options = {});

  const std::string& source_name() const;
  /// Connections ordered by id.
  const std::vector<Connection>& connections() const;
  /// Chunks in file order.
  const std::vector<ChunkSummary>& chunks() const;
  std::size_t message_count() const;

  /// Distinct topics, sorted.
  std::vector<std::string> Topics() const;

  /// Why the bag could not be read to its end, found at Open (a file cut short, a damaged index
  /// or chunk of a bag read front to back): connections() and chunks() hold what came before
  /// it, and every reader returns it after their messages. Damage inside an indexed bag's chunks
  /// is found by the reader when it gets there.
  const std::optional<Error>& damage() const;

  /// A reader of the messages on the given topics (all topics when `topics` is empty), in the
  /// given order. The reader shares the open file with the Bag and outlives it if need be.
  BagMessageReader Read(MessageOrder order, const std::vector<std::string>& topics = {}) const;

 private:
  explicit Bag(std::shared_ptr<const internal::BagCatalog> catalog);

  std::shared_ptr<const internal::BagCatalog> catalog_;
};

}  // namespace radcal::rosbag

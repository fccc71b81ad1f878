// BagMessageReader: the messages of a bag, one at a time, read chunk by chunk.
//
// Orders (the same as reading the whole bag and sorting it):
//   kFile  as stored: chunk by chunk in file order, each chunk in recording order;
//   kTime  by receive time, equal times in file order (as rosbag play does). A recorder with
//          several subscriber threads writes messages slightly out of time order, so chunks can
//          overlap in time: the reader merges the chunks whose time range has begun, reading a
//          chunk only once the next message due could be in it (its start_time from the index).
// Memory: the chunks being merged, usually one (two across a boundary where their times meet);
// a chunk is released once its last wanted message has been handed out, and chunks without a
// message on the wanted topics are never read. buffered_bytes() says how much is held.
//
// Errors end the stream: what came before the damage has been delivered, the error says where
// the damage is, and Next() returns std::nullopt afterwards.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/rosbag/bag_message.hpp"

namespace radcal::rosbag {

enum class MessageOrder {
  kFile,  // as stored: chunk by chunk, each chunk in recording order
  kTime,  // by receive time; equal times keep file order (as rosbag play does)
};

namespace internal {
struct BagCatalog;
class ConnectionTable;
}  // namespace internal

class BagMessageReader {
 public:
  BagMessageReader(BagMessageReader&&) noexcept;
  BagMessageReader& operator=(BagMessageReader&&) noexcept;
  BagMessageReader(const BagMessageReader&) = delete;
  BagMessageReader& operator=(const BagMessageReader&) = delete;
  ~BagMessageReader();

  /// The next message, or std::nullopt at the end. Its data and connection stay valid until the
  /// next call (the connection as long as the reader lives).
  Result<std::optional<BagMessage>> Next();

  /// True once the stream has ended, at the end of the bag or at an error.
  bool at_end() const { return ended_; }

  /// Uncompressed chunk bytes the reader holds now (views of a bag in memory not counted).
  std::size_t buffered_bytes() const;
  /// Chunks read so far.
  std::size_t chunks_read() const { return chunks_read_; }

 private:
  friend class Bag;
  struct LoadedChunk;

  BagMessageReader(std::shared_ptr<const internal::BagCatalog> catalog, MessageOrder order,
                   std::vector<bool> wanted_connections);

  Status LoadChunk(std::size_t chunk_index);
  void ReleaseExhaustedChunks();

  std::shared_ptr<const internal::BagCatalog> catalog_;
  MessageOrder order_;
  std::vector<bool> wanted_;  // by connection index
  std::unique_ptr<internal::ConnectionTable> connections_;
  std::vector<std::size_t> pending_;  // chunks not read yet, in the order they are needed
  std::size_t next_pending_ = 0;
  std::vector<std::unique_ptr<LoadedChunk>> loaded_;
  std::size_t chunks_read_ = 0;
  bool ended_ = false;
};

}  // namespace radcal::rosbag

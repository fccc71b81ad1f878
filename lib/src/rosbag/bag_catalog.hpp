// BagCatalog: what Bag::Open learns of a bag, shared by the Bag and its readers: the open file,
// the connections, and per chunk its summary, its per-connection message counts and where the
// index data records that follow it end.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bag_chunk.hpp"
#include "bag_record.hpp"
#include "byte_source.hpp"
#include "connection_table.hpp"
#include "radcal/core/result.hpp"
#include "radcal/rosbag/bag.hpp"
#include "radcal/rosbag/chunk_summary.hpp"
#include "radcal/rosbag/connection.hpp"

namespace radcal::rosbag::internal {

struct CatalogChunk {
  ChunkSummary summary;
  ConnectionCounts counts;
  /// "source: byte N: chunk info: " of the index record that described the chunk; empty when
  /// the chunk was read at Open (a bag read front to back), which checked it already.
  std::string described_by;
  /// Where the records after the chunk (its index data) end: the next chunk or index_pos.
  std::uint64_t records_end = 0;
};

struct BagCatalog {
  std::shared_ptr<const ByteSource> source;
  Region file;  // file.source is source.get()
  BagOptions options;
  ConnectionTable table;
  std::vector<Connection> connections;  // by id
  std::vector<CatalogChunk> chunks;     // in file order
  std::vector<ChunkSummary> summaries;  // the same, for Bag::chunks()
  std::optional<Error> damage;

  /// Index into `connections` of a connection id known to the table.
  std::size_t ConnectionIndex(std::uint32_t id) const;
};

}  // namespace radcal::rosbag::internal

#include "radcal/rosbag/bag_message_reader.hpp"

#include <algorithm>
#include <tuple>
#include <utility>

#include "bag_catalog.hpp"
#include "bag_chunk.hpp"
#include "connection_table.hpp"

namespace radcal::rosbag {
namespace {

// Where a message comes in the stream: receive time (kTime only, 0 for kFile), then file
// position. A chunk not read yet sorts as (its start_time, its offset, 0): before any message
// that could not come before one of its own.
using StreamKey = std::tuple<std::int64_t, std::uint64_t, std::uint64_t>;

}  // namespace

struct BagMessageReader::LoadedChunk {
  std::uint64_t file_offset = 0;
  internal::ChunkContents contents;
  std::vector<std::size_t> order;  // the wanted messages, in the order they are handed out
  std::size_t next = 0;

  bool exhausted() const { return next == order.size(); }
};

BagMessageReader::BagMessageReader(std::shared_ptr<const internal::BagCatalog> catalog,
                                   MessageOrder order, std::vector<bool> wanted_connections)
    : catalog_(std::move(catalog)),
      order_(order),
      wanted_(std::move(wanted_connections)),
      connections_(std::make_unique<internal::ConnectionTable>(catalog_->table)) {
  for (std::size_t i = 0; i < catalog_->chunks.size(); ++i) {
    for (const auto& [conn, count] : catalog_->chunks[i].counts) {
      if (count > 0 && wanted_[catalog_->ConnectionIndex(conn)]) {
        pending_.push_back(i);
        break;
      }
    }
  }
  if (order_ == MessageOrder::kTime) {
    std::stable_sort(pending_.begin(), pending_.end(), [this](std::size_t a, std::size_t b) {
      const ChunkSummary& x = catalog_->chunks[a].summary;
      const ChunkSummary& y = catalog_->chunks[b].summary;
      return std::pair(x.start_time, x.file_offset) < std::pair(y.start_time, y.file_offset);
    });
  }
}

BagMessageReader::BagMessageReader(BagMessageReader&&) noexcept = default;
BagMessageReader& BagMessageReader::operator=(BagMessageReader&&) noexcept = default;
BagMessageReader::~BagMessageReader() = default;

std::size_t BagMessageReader::buffered_bytes() const {
  std::size_t bytes = 0;
  for (const auto& chunk : loaded_) bytes += chunk->contents.storage.size();
  return bytes;
}

void BagMessageReader::ReleaseExhaustedChunks() {
  std::erase_if(loaded_,
                [](const std::unique_ptr<LoadedChunk>& chunk) { return chunk->exhausted(); });
}

Result<std::optional<BagMessage>> BagMessageReader::Next() {
  if (ended_) return std::optional<BagMessage>();
  // The message handed out last may live in a chunk that is done now; it is released only here,
  // so that message stayed valid until this call.
  ReleaseExhaustedChunks();
  const bool by_time = order_ == MessageOrder::kTime;
  while (true) {
    LoadedChunk* best = nullptr;
    StreamKey best_key;
    for (const auto& chunk : loaded_) {
      if (chunk->exhausted()) continue;
      const internal::ChunkMessage& message = chunk->contents.messages[chunk->order[chunk->next]];
      const StreamKey key{by_time ? message.receive_time.ns() : 0, chunk->file_offset,
                          message.offset_in_chunk};
      if (best == nullptr || key < best_key) {
        best = chunk.get();
        best_key = key;
      }
    }
    if (next_pending_ < pending_.size()) {
      const ChunkSummary& pending = catalog_->chunks[pending_[next_pending_]].summary;
      const StreamKey pending_key{by_time ? pending.start_time.ns() : 0, pending.file_offset, 0};
      if (best == nullptr || pending_key < best_key) {
        if (Status status = LoadChunk(pending_[next_pending_++]); !status.ok()) {
          ended_ = true;
          loaded_.clear();
          return status.error();
        }
        continue;
      }
    }
    if (best == nullptr) {
      ended_ = true;
      if (catalog_->damage) return *catalog_->damage;
      return std::optional<BagMessage>();
    }
    const internal::ChunkMessage& message = best->contents.messages[best->order[best->next++]];
    BagMessage out;
    out.connection = &catalog_->connections[catalog_->ConnectionIndex(message.conn)];
    out.receive_time = message.receive_time;
    out.data = message.data;
    out.chunk_offset = best->file_offset;
    out.offset_in_chunk = message.offset_in_chunk;
    return std::optional<BagMessage>(out);
  }
}

Status BagMessageReader::LoadChunk(std::size_t chunk_index) {
  const internal::CatalogChunk& entry = catalog_->chunks[chunk_index];
  const internal::Region& file = catalog_->file;
  Result<internal::ChunkContents> contents =
      internal::ReadChunk(file, entry.summary.file_offset, catalog_->options, *connections_,
                          internal::ConnectionRecords::kCheckAgainstIndex);
  if (!contents.ok()) return contents.error();
  ++chunks_read_;

  // A chunk the index described is checked against that description, and the index data
  // records after it against its contents (a chunk read at Open was checked then).
  if (!entry.described_by.empty()) {
    const std::string at_byte = std::to_string(entry.summary.file_offset);
    if (contents->counts != entry.counts) {
      return internal::ParseFailure(entry.described_by + "its per-connection message counts (" +
                                    internal::FormatCounts(entry.counts) +
                                    ") differ from the chunk at byte " + at_byte + " (" +
                                    internal::FormatCounts(contents->counts) + ")");
    }
    const ChunkSummary& found = contents->summary;
    if (found.message_count > 0 &&
        (found.start_time < entry.summary.start_time || found.end_time > entry.summary.end_time)) {
      return internal::ParseFailure(entry.described_by + "start_time .. end_time (" +
                                    std::to_string(entry.summary.start_time.ns()) + " .. " +
                                    std::to_string(entry.summary.end_time.ns()) +
                                    " ns) does not cover the messages of the "
                                    "chunk at byte " +
                                    at_byte + " (" + std::to_string(found.start_time.ns()) +
                                    " .. " + std::to_string(found.end_time.ns()) + " ns)");
    }
    for (std::uint64_t position = contents->end; position < entry.records_end;) {
      Result<internal::Record> record =
          internal::ReadRecord(file, position, internal::RecordData::kSkip);
      if (!record.ok()) return record.error();
      if (record->op == internal::kOpIndexData) {
        if (Status status = internal::CheckIndexData(file, *record, entry.summary.file_offset,
                                                     contents->counts);
            !status.ok()) {
          return status;
        }
      } else if (record->op == internal::kOpConnection) {
        Result<internal::Record> full =
            internal::ReadRecord(file, position, internal::RecordData::kRead);
        if (!full.ok()) return full.error();
        if (Status status = connections_->Check(file, *full, "the bag's index"); !status.ok()) {
          return status;
        }
      } else {
        return internal::ParseFailure(file.At(position) +
                                      "expected an index data record after the chunk at byte " +
                                      at_byte + ", found " + internal::OpDescription(record->op));
      }
      position = record->end;
    }
  }

  auto loaded = std::make_unique<LoadedChunk>();
  loaded->file_offset = entry.summary.file_offset;
  loaded->contents = std::move(*contents);
  const std::vector<internal::ChunkMessage>& messages = loaded->contents.messages;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    if (wanted_[catalog_->ConnectionIndex(messages[i].conn)]) loaded->order.push_back(i);
  }
  if (order_ == MessageOrder::kTime) {
    std::stable_sort(loaded->order.begin(), loaded->order.end(),
                     [&messages](std::size_t a, std::size_t b) {
                       return messages[a].receive_time < messages[b].receive_time;
                     });
  }
  loaded_.push_back(std::move(loaded));
  return Status::Ok();
}

}  // namespace radcal::rosbag

#include "radcal/rosbag/bag.hpp"

#include <algorithm>
#include <cassert>
#include <set>
#include <utility>

#include "bag_catalog.hpp"
#include "bag_chunk.hpp"
#include "bag_record.hpp"
#include "byte_source.hpp"
#include "connection_table.hpp"
#include "little_endian.hpp"

namespace radcal::rosbag {

const char* ToString(Compression compression) {
  switch (compression) {
    case Compression::kNone:
      return "none";
    case Compression::kBz2:
      return "bz2";
    case Compression::kLz4:
      return "lz4";
  }
  return "unknown";
}

std::string DescribeMessage(const BagMessage& message) {
  std::string text;
  if (message.connection != nullptr) {
    text = "topic " + message.connection->topic + " (" + message.connection->type + "), ";
  }
  return text + "message record at uncompressed byte " + std::to_string(message.offset_in_chunk) +
         " of the chunk at byte " + std::to_string(message.chunk_offset);
}

namespace internal {

std::size_t BagCatalog::ConnectionIndex(std::uint32_t id) const {
  const auto found = std::lower_bound(
      connections.begin(), connections.end(), id,
      [](const Connection& connection, std::uint32_t value) { return connection.id < value; });
  assert(found != connections.end() && found->id == id);
  return static_cast<std::size_t>(found - connections.begin());
}

}  // namespace internal

namespace {

using internal::AsText;
using internal::BagCatalog;
using internal::CatalogChunk;
using internal::ConnectionCounts;
using internal::Escape;
using internal::FieldReader;
using internal::kMagic;
using internal::kMagicPrefix;
using internal::LoadLittleEndian;
using internal::OpDescription;
using internal::ParseFailure;
using internal::Record;
using internal::RecordData;

struct ChunkInfo {
  std::uint64_t chunk_pos = 0;
  Timestamp start_time;
  Timestamp end_time;
  ConnectionCounts counts;
  std::string prefix;  // "source: byte N: chunk info: "
};

Result<ChunkInfo> ParseChunkInfo(const internal::Region& file, const Record& record) {
  const FieldReader fields(file, record, record.fields, "chunk info");
  Result<std::uint32_t> version = fields.U32("ver");
  if (!version.ok()) return version.error();
  if (*version != internal::kIndexVersion) {
    return ParseFailure(fields.Prefix() + "expected ver=1, found ver=" + std::to_string(*version));
  }
  ChunkInfo info;
  info.prefix = fields.Prefix();
  Result<std::uint64_t> chunk_pos = fields.U64("chunk_pos");
  if (!chunk_pos.ok()) return chunk_pos.error();
  info.chunk_pos = *chunk_pos;
  Result<Timestamp> start = fields.Time("start_time");
  if (!start.ok()) return start.error();
  Result<Timestamp> end = fields.Time("end_time");
  if (!end.ok()) return end.error();
  info.start_time = *start;
  info.end_time = *end;
  Result<std::uint32_t> count = fields.U32("count");
  if (!count.ok()) return count.error();
  if (record.data_length != std::uint64_t{*count} * internal::kChunkInfoEntryBytes) {
    return ParseFailure(fields.Prefix() + "expected " + std::to_string(*count) + " entries of " +
                        std::to_string(internal::kChunkInfoEntryBytes) + " bytes, found " +
                        std::to_string(record.data_length) + " bytes of data");
  }
  for (std::uint32_t i = 0; i < *count; ++i) {
    const std::uint8_t* entry =
        record.data.data() + std::size_t{i} * internal::kChunkInfoEntryBytes;
    const std::uint32_t messages = LoadLittleEndian<std::uint32_t>(entry + 4);
    if (messages > 0) info.counts[LoadLittleEndian<std::uint32_t>(entry)] += messages;
  }
  return info;
}

std::string CountsDiffer(const ChunkInfo& info, const ConnectionCounts& in_chunk) {
  return info.prefix + "its per-connection message counts (" + internal::FormatCounts(info.counts) +
         ") differ from the chunk at byte " + std::to_string(info.chunk_pos) + " (" +
         internal::FormatCounts(in_chunk) + ")";
}

// Fills a catalog from the file: the bag header, then the index, or a walk over every record
// when there is no usable index.
class CatalogBuilder {
 public:
  CatalogBuilder(std::shared_ptr<const internal::ByteSource> source, std::string source_name,
                 const BagOptions& options)
      : catalog_(std::make_shared<BagCatalog>()) {
    catalog_->source = std::move(source);
    catalog_->file.source = catalog_->source.get();
    catalog_->file.source_name = std::move(source_name);
    catalog_->options = options;
  }

  Result<std::shared_ptr<const BagCatalog>> Run() {
    if (Status status = ReadMagic(); !status.ok()) return status.error();
    const std::uint64_t size = file().size();
    if (kMagic.size() == size) {
      return ParseFailure(file().At(kMagic.size()) +
                          "expected the bag header record, found the end of the file");
    }
    Result<Record> header = internal::ReadRecord(file(), kMagic.size(), RecordData::kSkip);
    if (!header.ok()) return header.error();
    if (Status status = ParseBagHeader(*header); !status.ok()) return status.error();
    const std::uint64_t header_end = header->end;

    if (index_pos_ == 0) {
      // Never closed: its records up to where the recording stopped.
      Scan(header_end, size);
    } else if (index_pos_ > size) {
      Scan(header_end, size);
      std::string message = file().At(kMagic.size()) + "bag header: index_pos " +
                            std::to_string(index_pos_) + " lies beyond the end of the file (" +
                            std::to_string(size) + " bytes): the file is truncated";
      ErrorCode code = ErrorCode::kParseError;
      if (catalog_->damage) {
        message += "; " + catalog_->damage->message;
        code = catalog_->damage->code;
      }
      catalog_->damage = Error{code, std::move(message)};
    } else if (Status index = ReadIndex(header_end); !index.ok()) {
      // A damaged index: the chunks are read front to back, and the index's damage is reported
      // after their messages (unless a chunk is damaged first).
      catalog_->table = {};
      catalog_->chunks.clear();
      Scan(header_end, std::max(index_pos_, header_end));
      if (!catalog_->damage) catalog_->damage = index.error();
    }
    catalog_->connections = catalog_->table.Connections();
    for (const CatalogChunk& chunk : catalog_->chunks) catalog_->summaries.push_back(chunk.summary);
    return std::shared_ptr<const BagCatalog>(std::move(catalog_));
  }

 private:
  const internal::Region& file() const { return catalog_->file; }

  Status ReadMagic() {
    std::vector<std::uint8_t> storage;
    const std::size_t length =
        static_cast<std::size_t>(std::min<std::uint64_t>(kMagic.size(), file().size()));
    Result<std::span<const std::uint8_t>> bytes = file().source->Read(0, length, storage);
    if (!bytes.ok()) return bytes.error();
    if (bytes->size() < kMagic.size()) {
      return ParseFailure(file().At(0) + "expected the 13-byte magic '#ROSBAG V2.0\\n', found " +
                          std::to_string(bytes->size()) + " bytes '" + Escape(AsText(*bytes)) +
                          "'");
    }
    const std::string_view magic = AsText(*bytes);
    if (magic == kMagic) return Status::Ok();
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) about "'" + std::string.
    std::string found = "'";
    found += Escape(magic);
    found += "'";
    if (magic.starts_with(kMagicPrefix)) {
      return Error{ErrorCode::kUnsupported, file().At(0) + "bag format " + found +
                                                " is not supported, only '#ROSBAG V2.0\\n'"};
    }
    return ParseFailure(file().At(0) + "expected the magic '#ROSBAG V2.0\\n', found " + found);
  }

  Status ParseBagHeader(const Record& record) {
    if (record.op != internal::kOpBagHeader) {
      return ParseFailure(file().At(record.offset) +
                          "expected the bag header record (op 0x03), found " +
                          OpDescription(record.op));
    }
    const FieldReader fields(file(), record, record.fields, "bag header");
    Result<std::uint64_t> index_pos = fields.U64("index_pos");
    if (!index_pos.ok()) return index_pos.error();
    Result<std::uint32_t> conn_count = fields.U32("conn_count");
    if (!conn_count.ok()) return conn_count.error();
    Result<std::uint32_t> chunk_count = fields.U32("chunk_count");
    if (!chunk_count.ok()) return chunk_count.error();
    index_pos_ = *index_pos;
    header_conn_count_ = *conn_count;
    header_chunk_count_ = *chunk_count;
    header_prefix_ = fields.Prefix();
    return Status::Ok();
  }

  // The index section: connection records and chunk info records from index_pos to the end,
  // then each chunk's record header.
  Status ReadIndex(std::uint64_t header_end) {
    if (index_pos_ < header_end) {
      return ParseFailure(header_prefix_ + "index_pos " + std::to_string(index_pos_) +
                          " lies inside the bag header, which ends at byte " +
                          std::to_string(header_end));
    }
    std::vector<ChunkInfo> infos;
    for (std::uint64_t position = index_pos_; position < file().size();) {
      Result<Record> record = internal::ReadRecord(file(), position, RecordData::kRead);
      if (!record.ok()) return record.error();
      if (record->op == internal::kOpConnection) {
        if (Status status = catalog_->table.Define(file(), *record); !status.ok()) return status;
      } else if (record->op == internal::kOpChunkInfo) {
        Result<ChunkInfo> info = ParseChunkInfo(file(), *record);
        if (!info.ok()) return info.error();
        infos.push_back(std::move(*info));
      } else {
        return ParseFailure(file().At(position) +
                            "expected a connection or chunk info record in the index section, "
                            "found " +
                            OpDescription(record->op));
      }
      position = record->end;
    }
    if (header_chunk_count_ != infos.size()) {
      return ParseFailure(header_prefix_ + "chunk_count is " + std::to_string(header_chunk_count_) +
                          ", the index holds " + std::to_string(infos.size()) +
                          " chunk info records");
    }
    if (header_conn_count_ != catalog_->table.size()) {
      return ParseFailure(header_prefix_ + "conn_count is " + std::to_string(header_conn_count_) +
                          ", the index defines " + std::to_string(catalog_->table.size()) +
                          " connections");
    }
    std::stable_sort(infos.begin(), infos.end(), [](const ChunkInfo& a, const ChunkInfo& b) {
      return a.chunk_pos < b.chunk_pos;
    });
    for (std::size_t i = 0; i < infos.size(); ++i) {
      const ChunkInfo& info = infos[i];
      const std::uint64_t next = i + 1 < infos.size() ? infos[i + 1].chunk_pos : index_pos_;
      if (next == info.chunk_pos) {
        return ParseFailure(info.prefix + "chunk_pos " + std::to_string(info.chunk_pos) +
                            " is named by a second chunk info record");
      }
      Result<CatalogChunk> chunk = DescribeChunk(info, header_end, next);
      if (!chunk.ok()) return chunk.error();
      catalog_->chunks.push_back(std::move(*chunk));
    }
    return Status::Ok();
  }

  Result<CatalogChunk> DescribeChunk(const ChunkInfo& info, std::uint64_t header_end,
                                     std::uint64_t next) const {
    const std::string not_a_chunk = info.prefix + "chunk_pos " + std::to_string(info.chunk_pos) +
                                    " is not the offset of a chunk record";
    if (info.chunk_pos < header_end || info.chunk_pos >= index_pos_) {
      return ParseFailure(not_a_chunk + " between the bag header and the index");
    }
    Result<Record> record = internal::ReadRecord(file(), info.chunk_pos, RecordData::kSkip);
    if (!record.ok()) return ParseFailure(not_a_chunk + " (" + record.error().message + ")");
    if (record->op != internal::kOpChunk) {
      return ParseFailure(not_a_chunk + " (it holds " + OpDescription(record->op) + ")");
    }
    if (record->end > next) {
      return ParseFailure(info.prefix + "the chunk at byte " + std::to_string(info.chunk_pos) +
                          " ends at byte " + std::to_string(record->end) +
                          ", beyond the next chunk or the index at byte " + std::to_string(next));
    }
    for (const auto& [conn, count] : info.counts) {
      if (!catalog_->table.Contains(conn)) {
        return ParseFailure(info.prefix + "counts messages of connection " + std::to_string(conn) +
                            ", which the index does not define");
      }
    }
    Result<ChunkSummary> summary = internal::ParseChunkHeader(file(), *record, catalog_->options);
    if (!summary.ok()) return summary.error();
    CatalogChunk chunk;
    chunk.summary = *summary;
    for (const auto& [conn, count] : info.counts) chunk.summary.message_count += count;
    if (chunk.summary.message_count > 0) {
      chunk.summary.start_time = info.start_time;
      chunk.summary.end_time = info.end_time;
    }
    chunk.counts = info.counts;
    chunk.described_by = info.prefix;
    chunk.records_end = next;
    return chunk;
  }

  // Walks the records in [begin, end) one at a time, reading every chunk to learn its
  // connections, counts and times; the first damage ends the walk and becomes the bag's damage.
  void Scan(std::uint64_t begin, std::uint64_t end) {
    if (Status status = ScanRecords(begin, end); !status.ok()) catalog_->damage = status.error();
  }

  Status ScanRecords(std::uint64_t begin, std::uint64_t end) {
    std::vector<ConnectionCounts> chunk_counts;  // of the chunks read so far
    for (std::uint64_t position = begin; position < end;) {
      Result<Record> record = internal::ReadRecord(file(), position, RecordData::kSkip);
      if (!record.ok()) return record.error();
      switch (record->op) {
        case internal::kOpChunk: {
          Result<internal::ChunkContents> contents =
              internal::ReadChunk(file(), position, catalog_->options, catalog_->table,
                                  internal::ConnectionRecords::kDefine);
          if (!contents.ok()) return contents.error();
          CatalogChunk chunk;
          chunk.summary = contents->summary;
          chunk.counts = std::move(contents->counts);
          catalog_->chunks.push_back(std::move(chunk));
          break;
        }
        case internal::kOpIndexData:
          if (catalog_->chunks.empty()) {
            return ParseFailure(file().At(position) +
                                "index data: index data record before any chunk");
          }
          if (Status status = internal::CheckIndexData(file(), *record,
                                                       catalog_->chunks.back().summary.file_offset,
                                                       catalog_->chunks.back().counts);
              !status.ok()) {
            return status;
          }
          break;
        case internal::kOpConnection:
        case internal::kOpChunkInfo: {
          Result<Record> full = internal::ReadRecord(file(), position, RecordData::kRead);
          if (!full.ok()) return full.error();
          const Status status = full->op == internal::kOpConnection
                                    ? catalog_->table.Define(file(), *full)
                                    : CheckChunkInfo(*full);
          if (!status.ok()) return status;
          break;
        }
        default:
          return ParseFailure(file().At(position) +
                              "expected a chunk, index data, connection or chunk info record, "
                              "found " +
                              OpDescription(record->op));
      }
      position = record->end;
    }
    return Status::Ok();
  }

  // A chunk info record met while walking a bag front to back: it must describe a chunk read.
  Status CheckChunkInfo(const Record& record) const {
    Result<ChunkInfo> info = ParseChunkInfo(file(), record);
    if (!info.ok()) return info.error();
    for (const CatalogChunk& chunk : catalog_->chunks) {
      if (chunk.summary.file_offset != info->chunk_pos) continue;
      if (chunk.counts != info->counts) return ParseFailure(CountsDiffer(*info, chunk.counts));
      return Status::Ok();
    }
    return ParseFailure(info->prefix + "chunk_pos " + std::to_string(info->chunk_pos) +
                        " is not the offset of a chunk record");
  }

  std::shared_ptr<BagCatalog> catalog_;
  std::uint64_t index_pos_ = 0;
  std::uint32_t header_conn_count_ = 0;
  std::uint32_t header_chunk_count_ = 0;
  std::string header_prefix_;
};

}  // namespace

Bag::Bag(std::shared_ptr<const internal::BagCatalog> catalog) : catalog_(std::move(catalog)) {}

Result<Bag> Bag::Parse(std::vector<std::uint8_t> bytes, std::string source_name,
                       const BagOptions& options) {
  Result<std::shared_ptr<const BagCatalog>> catalog =
      CatalogBuilder(internal::MakeMemoryByteSource(std::move(bytes)), std::move(source_name),
                     options)
          .Run();
  if (!catalog.ok()) return catalog.error();
  return Bag(std::move(*catalog));
}

Result<Bag> Bag::Open(const std::filesystem::path& path, const BagOptions& options) {
  Result<std::shared_ptr<const internal::ByteSource>> source = internal::OpenFileByteSource(path);
  if (!source.ok()) return source.error();
  Result<std::shared_ptr<const BagCatalog>> catalog =
      CatalogBuilder(std::move(*source), path.string(), options).Run();
  if (!catalog.ok()) return catalog.error();
  return Bag(std::move(*catalog));
}

const std::string& Bag::source_name() const {
  return catalog_->file.source_name;
}
const std::vector<Connection>& Bag::connections() const {
  return catalog_->connections;
}
const std::vector<ChunkSummary>& Bag::chunks() const {
  return catalog_->summaries;
}
const std::optional<Error>& Bag::damage() const {
  return catalog_->damage;
}

std::size_t Bag::message_count() const {
  std::size_t count = 0;
  for (const ChunkSummary& chunk : catalog_->summaries) count += chunk.message_count;
  return count;
}

std::vector<std::string> Bag::Topics() const {
  std::set<std::string> topics;
  for (const Connection& connection : catalog_->connections) topics.insert(connection.topic);
  return {topics.begin(), topics.end()};
}

BagMessageReader Bag::Read(MessageOrder order, const std::vector<std::string>& topics) const {
  const std::vector<Connection>& connections = catalog_->connections;
  std::vector<bool> wanted(connections.size(), topics.empty());
  for (std::size_t i = 0; i < connections.size(); ++i) {
    if (std::find(topics.begin(), topics.end(), connections[i].topic) != topics.end()) {
      wanted[i] = true;
    }
  }
  return BagMessageReader(catalog_, order, std::move(wanted));
}

}  // namespace radcal::rosbag

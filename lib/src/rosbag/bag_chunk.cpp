#include "bag_chunk.hpp"

#include <algorithm>
#include <memory>
#include <string>
#include <utility>

#include "chunk_decompression.hpp"

namespace radcal::rosbag::internal {

std::string FormatCounts(const ConnectionCounts& counts) {
  std::string text;
  for (const auto& [conn, count] : counts) {
    if (!text.empty()) text += ", ";
    text += std::to_string(conn) + ": " + std::to_string(count);
  }
  return text.empty() ? "none" : text;
}

Result<ChunkSummary> ParseChunkHeader(const Region& file, const Record& record,
                                      const BagOptions& options) {
  const FieldReader fields(file, record, record.fields, "chunk");
  Result<std::string> compression_name = fields.Text("compression");
  if (!compression_name.ok()) return compression_name.error();
  Result<std::uint32_t> size = fields.U32("size");
  if (!size.ok()) return size.error();

  ChunkSummary summary;
  summary.file_offset = record.offset;
  summary.stored_bytes = record.data_length;
  summary.uncompressed_bytes = *size;
  if (*compression_name == "none") {
    summary.compression = Compression::kNone;
    if (*size != record.data_length) {
      return ParseFailure(fields.Prefix() + "uncompressed chunk declares size " +
                          std::to_string(*size) + ", expected its data length " +
                          std::to_string(record.data_length));
    }
  } else if (*compression_name == "bz2" || *compression_name == "lz4") {
    summary.compression = *compression_name == "bz2" ? Compression::kBz2 : Compression::kLz4;
    if (*size > options.max_chunk_bytes) {
      return ParseFailure(fields.Prefix() + "declares " + std::to_string(*size) +
                          " uncompressed bytes, more than the limit of " +
                          std::to_string(options.max_chunk_bytes) +
                          " (BagOptions::max_chunk_bytes)");
    }
  } else {
    return Error{ErrorCode::kUnsupported, fields.Prefix() + "compression '" +
                                              Escape(*compression_name) +
                                              "' is not supported, expected none, bz2 or lz4"};
  }
  return summary;
}

Result<ChunkContents> ReadChunk(const Region& file, std::uint64_t offset, const BagOptions& options,
                                ConnectionTable& connections, ConnectionRecords mode) {
  Result<Record> record = ReadRecord(file, offset, RecordData::kRead);
  if (!record.ok()) return record.error();
  if (record->op != kOpChunk) {
    return ParseFailure(file.At(offset) + "expected a chunk record, found " +
                        OpDescription(record->op));
  }
  Result<ChunkSummary> summary = ParseChunkHeader(file, *record, options);
  if (!summary.ok()) return summary.error();

  ChunkContents chunk;
  chunk.summary = *summary;
  chunk.end = record->end;
  std::span<const std::uint8_t> contents;
  if (summary->compression == Compression::kNone) {
    chunk.storage = std::move(record->data_storage);  // a moved vector keeps its buffer
    contents = record->data;
  } else {
    Result<std::vector<std::uint8_t>> decompressed =
        summary->compression == Compression::kBz2
            ? DecompressBz2(record->data, summary->uncompressed_bytes)
            : DecompressLz4Frame(record->data, summary->uncompressed_bytes);
    if (!decompressed.ok()) {
      const FieldReader fields(file, *record, record->fields, "chunk");
      return Error{decompressed.error().code,
                   fields.Prefix() + ToString(summary->compression) + " data of " +
                       std::to_string(record->data_length) + " bytes at byte " +
                       std::to_string(record->data_offset) + ": " + decompressed.error().message};
    }
    chunk.storage = std::move(*decompressed);
    contents = chunk.storage;
  }
  // The compressed bytes are not needed any more.
  record->data = {};
  record->data_storage = {};

  const std::unique_ptr<const ByteSource> bytes = MakeViewByteSource(contents);
  Region region;
  region.source = bytes.get();
  region.source_name = file.source_name;
  region.chunk_offset = offset;
  region.compression = summary->compression;
  region.file_offset_of_data = record->data_offset;

  std::uint64_t position = 0;
  while (position < contents.size()) {
    Result<Record> inner = ReadRecord(region, position, RecordData::kRead);
    if (!inner.ok()) return inner.error();
    if (inner->op == kOpConnection) {
      const Status status = mode == ConnectionRecords::kDefine
                                ? connections.Define(region, *inner)
                                : connections.Check(region, *inner, "the bag's index");
      if (!status.ok()) return status.error();
    } else if (inner->op == kOpMessageData) {
      const FieldReader inner_fields(region, *inner, inner->fields, "message data");
      Result<std::uint32_t> conn = inner_fields.U32("conn");
      if (!conn.ok()) return conn.error();
      Result<Timestamp> time = inner_fields.Time("time");
      if (!time.ok()) return time.error();
      if (!connections.Contains(*conn)) {
        return ParseFailure(inner_fields.Prefix() + "refers to connection " +
                            std::to_string(*conn) + ", which no earlier connection record defines");
      }
      // inner->data views `contents` (a view source never copies), so it outlives `inner`.
      chunk.messages.push_back({*conn, *time, inner->data, position});
      ++chunk.counts[*conn];
    } else {
      return ParseFailure(region.At(position) +
                          "expected a connection or message data record inside a chunk, found " +
                          OpDescription(inner->op));
    }
    position = inner->end;
  }
  chunk.summary.message_count = chunk.messages.size();
  if (!chunk.messages.empty()) {
    const auto [earliest, latest] =
        std::minmax_element(chunk.messages.begin(), chunk.messages.end(),
                            [](const ChunkMessage& a, const ChunkMessage& b) {
                              return a.receive_time < b.receive_time;
                            });
    chunk.summary.start_time = earliest->receive_time;
    chunk.summary.end_time = latest->receive_time;
  }
  return chunk;
}

Status CheckIndexData(const Region& file, const Record& record, std::uint64_t chunk_offset,
                      const ConnectionCounts& counts) {
  const FieldReader fields(file, record, record.fields, "index data");
  Result<std::uint32_t> version = fields.U32("ver");
  if (!version.ok()) return version.error();
  if (*version != kIndexVersion) {
    return ParseFailure(fields.Prefix() + "expected ver=1, found ver=" + std::to_string(*version));
  }
  Result<std::uint32_t> conn = fields.U32("conn");
  if (!conn.ok()) return conn.error();
  Result<std::uint32_t> count = fields.U32("count");
  if (!count.ok()) return count.error();
  if (record.data_length != std::uint64_t{*count} * kIndexEntryBytes) {
    return ParseFailure(fields.Prefix() + "expected " + std::to_string(*count) + " entries of " +
                        std::to_string(kIndexEntryBytes) + " bytes, found " +
                        std::to_string(record.data_length) + " bytes of data");
  }
  const auto found = counts.find(*conn);
  const std::size_t in_chunk = found == counts.end() ? 0 : found->second;
  if (in_chunk != *count) {
    return ParseFailure(fields.Prefix() + "indexes " + std::to_string(*count) +
                        " messages of connection " + std::to_string(*conn) +
                        ", the chunk at byte " + std::to_string(chunk_offset) + " holds " +
                        std::to_string(in_chunk));
  }
  return Status::Ok();
}

}  // namespace radcal::rosbag::internal

#include "radcal/rosbag/bag.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string_view>
#include <utility>

#include "chunk_decompression.hpp"
#include "little_endian.hpp"
#include "radcal/io/byte_capture.hpp"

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

namespace {

using internal::LoadLittleEndian;

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::string_view kMagicPrefix = "#ROSBAG V";

constexpr std::uint8_t kOpMessageData = 0x02;
constexpr std::uint8_t kOpBagHeader = 0x03;
constexpr std::uint8_t kOpIndexData = 0x04;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;

constexpr std::uint32_t kIndexVersion = 1;
constexpr std::size_t kIndexEntryBytes = 12;     // u32 sec, u32 nsec, u32 offset
constexpr std::size_t kChunkInfoEntryBytes = 8;  // u32 conn, u32 count
constexpr std::uint32_t kNanosecondsPerSecond = 1'000'000'000;

std::string OpHex(std::uint8_t op) {
  char text[8];
  std::snprintf(text, sizeof(text), "0x%02X", op);
  return text;
}

/// "index data", or "op 0x01" for an op the format does not define.
std::string OpName(std::uint8_t op) {
  switch (op) {
    case kOpMessageData:
      return "message data";
    case kOpBagHeader:
      return "bag header";
    case kOpIndexData:
      return "index data";
    case kOpChunk:
      return "chunk";
    case kOpChunkInfo:
      return "chunk info";
    case kOpConnection:
      return "connection";
    default:
      break;
  }
  return "op " + OpHex(op);
}

/// "op 0x04 (index data)", or "op 0x01 (unknown)".
std::string OpDescription(std::uint8_t op) {
  const std::string name = OpName(op);
  return "op " + OpHex(op) + " (" + (name.starts_with("op ") ? "unknown" : name) + ")";
}

std::string_view AsText(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

/// Printable form of bytes for messages: ASCII as is, everything else as \xNN.
std::string Escape(std::string_view bytes) {
  std::string text;
  for (const char character : bytes) {
    const auto byte = static_cast<std::uint8_t>(character);
    if (byte == '\n') {
      text += "\\n";
    } else if (byte >= 0x20 && byte < 0x7F) {
      text += static_cast<char>(byte);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof(hex), "\\x%02X", byte);
      text += hex;
    }
  }
  return text;
}

/// A run of records (the file, or one chunk's uncompressed data) and how to name positions in it.
struct Region {
  std::span<const std::uint8_t> bytes;
  std::string source_name;
  /// Set for a chunk: its record's offset in the file and its compression.
  std::optional<std::uint64_t> chunk_offset;
  Compression compression = Compression::kNone;
  /// For an uncompressed chunk, where its data starts in the file (so positions name file bytes).
  std::uint64_t file_offset_of_data = 0;

  /// "source: byte N", naming file bytes wherever the position has one.
  std::string Where(std::uint64_t offset) const {
    if (!chunk_offset) return source_name + ": byte " + std::to_string(offset);
    if (compression == Compression::kNone) {
      return source_name + ": byte " + std::to_string(file_offset_of_data + offset) +
             " (in the chunk at byte " + std::to_string(*chunk_offset) + ")";
    }
    return source_name + ": chunk at byte " + std::to_string(*chunk_offset) + " (" +
           ToString(compression) + "), uncompressed byte " + std::to_string(offset);
  }
  std::string At(std::uint64_t offset) const { return Where(offset) + ": "; }
  const char* Name() const { return chunk_offset ? "chunk" : "file"; }
};

struct Field {
  std::string_view name;
  std::span<const std::uint8_t> value;
};

struct Record {
  std::uint64_t offset = 0;  // of the record in its region
  std::uint8_t op = 0;
  std::vector<Field> fields;
  std::span<const std::uint8_t> data;
  std::uint64_t data_offset = 0;
  std::uint64_t end = 0;
};

Error ParseFailure(std::string message) {
  return Error{ErrorCode::kParseError, std::move(message)};
}

/// Parses {u32 length, "name=value"} fields filling exactly bytes[begin, begin + length).
Result<std::vector<Field>> ParseFields(const Region& region, std::uint64_t begin,
                                       std::uint64_t length, const char* what) {
  std::vector<Field> fields;
  std::uint64_t position = begin;
  const std::uint64_t end = begin + length;
  while (position < end) {
    const std::uint64_t left = end - position;
    if (left < 4) {
      return ParseFailure(region.At(position) + "expected a 4-byte field length in the " + what +
                          ", found " + std::to_string(left) + " bytes before its end");
    }
    const std::uint32_t field_length = LoadLittleEndian<std::uint32_t>(&region.bytes[position]);
    if (field_length > left - 4) {
      return ParseFailure(region.At(position) + what + " field length " +
                          std::to_string(field_length) + " exceeds the " +
                          std::to_string(left - 4) + " bytes left in the " + what);
    }
    const std::span<const std::uint8_t> field = region.bytes.subspan(position + 4, field_length);
    const auto equals = std::find(field.begin(), field.end(), std::uint8_t{'='});
    if (equals == field.end()) {
      return ParseFailure(region.At(position) + "expected 'name=value' in the " + what +
                          ", found no '=' in a field of " + std::to_string(field_length) +
                          " bytes");
    }
    const auto name_length = static_cast<std::size_t>(equals - field.begin());
    if (name_length == 0) {
      return ParseFailure(region.At(position) + "expected a field name before '=' in the " + what);
    }
    Field parsed{AsText(field.first(name_length)), field.subspan(name_length + 1)};
    for (const Field& earlier : fields) {
      if (earlier.name == parsed.name) {
        return ParseFailure(region.At(position) + "duplicate field '" + std::string(parsed.name) +
                            "' in the " + what);
      }
    }
    fields.push_back(parsed);
    position += 4 + std::uint64_t{field_length};
  }
  return fields;
}

Result<Record> ParseRecord(const Region& region, std::uint64_t offset) {
  const std::uint64_t size = region.bytes.size();
  const std::uint64_t remaining = size - offset;
  if (remaining < 4) {
    return ParseFailure(region.At(offset) + "expected a 4-byte record header length, found " +
                        std::to_string(remaining) + " bytes before the end of the " +
                        region.Name());
  }
  const std::uint32_t header_length = LoadLittleEndian<std::uint32_t>(&region.bytes[offset]);
  if (header_length > remaining - 4) {
    return ParseFailure(region.At(offset) + "record header length " +
                        std::to_string(header_length) + " exceeds the " +
                        std::to_string(remaining - 4) + " bytes that remain of the " +
                        region.Name());
  }
  Result<std::vector<Field>> fields =
      ParseFields(region, offset + 4, header_length, "record header");
  if (!fields.ok()) return fields.error();

  Record record;
  record.offset = offset;
  record.fields = std::move(*fields);
  const auto op = std::find_if(record.fields.begin(), record.fields.end(),
                               [](const Field& f) { return f.name == "op"; });
  if (op == record.fields.end()) {
    return ParseFailure(region.At(offset) + "record header has no 'op' field");
  }
  if (op->value.size() != 1) {
    return ParseFailure(region.At(offset) + "expected a 1-byte 'op' field, found " +
                        std::to_string(op->value.size()) + " bytes");
  }
  record.op = op->value[0];

  const std::uint64_t length_offset = offset + 4 + header_length;
  const std::uint64_t after_header = size - length_offset;
  if (after_header < 4) {
    return ParseFailure(region.At(length_offset) + "expected the 4-byte data length of the " +
                        OpName(record.op) + " record, found " + std::to_string(after_header) +
                        " bytes before the end of the " + region.Name());
  }
  const std::uint32_t data_length = LoadLittleEndian<std::uint32_t>(&region.bytes[length_offset]);
  if (data_length > after_header - 4) {
    return ParseFailure(region.At(length_offset) + OpName(record.op) + " record data length " +
                        std::to_string(data_length) + " exceeds the " +
                        std::to_string(after_header - 4) + " bytes that remain of the " +
                        region.Name());
  }
  record.data_offset = length_offset + 4;
  record.data = region.bytes.subspan(record.data_offset, data_length);
  record.end = record.data_offset + data_length;
  return record;
}

const Field* FindField(const std::vector<Field>& fields, std::string_view name) {
  for (const Field& field : fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

/// Reads required fields of one record (or of a connection's field list) with uniform errors.
class FieldReader {
 public:
  FieldReader(const Region& region, const Record& record, const std::vector<Field>& fields,
              std::string what)
      : region_(region), record_(record), fields_(fields), what_(std::move(what)) {}

  Result<std::span<const std::uint8_t>> Bytes(std::string_view name, std::size_t size) const {
    const Field* field = FindField(fields_, name);
    if (field == nullptr) return Missing(name);
    if (field->value.size() != size) {
      return ParseFailure(Prefix() + "expected field '" + std::string(name) + "' of " +
                          std::to_string(size) + " bytes, found " +
                          std::to_string(field->value.size()) + " bytes");
    }
    return field->value;
  }

  Result<std::uint32_t> U32(std::string_view name) const {
    Result<std::span<const std::uint8_t>> bytes = Bytes(name, 4);
    if (!bytes.ok()) return bytes.error();
    return LoadLittleEndian<std::uint32_t>(bytes->data());
  }

  Result<std::uint64_t> U64(std::string_view name) const {
    Result<std::span<const std::uint8_t>> bytes = Bytes(name, 8);
    if (!bytes.ok()) return bytes.error();
    return LoadLittleEndian<std::uint64_t>(bytes->data());
  }

  /// ros::Time: u32 seconds then u32 nanoseconds.
  Result<Timestamp> Time(std::string_view name) const {
    Result<std::span<const std::uint8_t>> bytes = Bytes(name, 8);
    if (!bytes.ok()) return bytes.error();
    const std::uint32_t sec = LoadLittleEndian<std::uint32_t>(bytes->data());
    const std::uint32_t nsec = LoadLittleEndian<std::uint32_t>(bytes->data() + 4);
    if (nsec >= kNanosecondsPerSecond) {
      return ParseFailure(Prefix() + "field '" + std::string(name) + "' has " +
                          std::to_string(nsec) + " nanoseconds, expected fewer than 1e9");
    }
    return Timestamp(std::int64_t{sec} * kNanosecondsPerSecond + nsec);
  }

  Result<std::string> Text(std::string_view name) const {
    const Field* field = FindField(fields_, name);
    if (field == nullptr) return Missing(name);
    return std::string(AsText(field->value));
  }

  std::string Prefix() const { return region_.At(record_.offset) + what_ + ": "; }

 private:
  Error Missing(std::string_view name) const {
    return ParseFailure(Prefix() + "missing field '" + std::string(name) + "'");
  }

  const Region& region_;
  const Record& record_;
  const std::vector<Field>& fields_;
  std::string what_;
};

}  // namespace

// Walks the records of one file; friend of Bag so that it fills the Bag directly.
class BagParser {
 public:
  BagParser(std::vector<std::uint8_t> bytes, std::string source_name, const BagOptions& options)
      : options_(options) {
    bag_.file_bytes_ = std::move(bytes);
    bag_.source_name_ = std::move(source_name);
    file_.bytes = bag_.file_bytes_;
    file_.source_name = bag_.source_name_;
  }

  Result<Bag> Run() {
    if (Status status = ParseFile(); !status.ok()) return status.error();
    Finish();
    return std::move(bag_);
  }

 private:
  struct ParsedConnection {
    Connection connection;
    std::string defined_at;  // for a redefinition's error message
  };
  // Messages per connection id, for one chunk.
  using ConnectionCounts = std::map<std::uint32_t, std::size_t>;

  Status ParseFile() {
    const std::span<const std::uint8_t> bytes = file_.bytes;
    if (bytes.size() < kMagic.size()) {
      return ParseFailure(file_.At(0) + "expected the 13-byte magic '#ROSBAG V2.0\\n', found " +
                          std::to_string(bytes.size()) + " bytes '" + Escape(AsText(bytes)) + "'");
    }
    const std::string_view magic = AsText(bytes.first(kMagic.size()));
    if (magic != kMagic) {
      // Appended piecewise: GCC 12 warns falsely (-Wrestrict) about "'" + std::string.
      std::string found = "'";
      found += Escape(magic);
      found += "'";
      if (magic.starts_with(kMagicPrefix)) {
        return Error{ErrorCode::kUnsupported, file_.At(0) + "bag format " + found +
                                                  " is not supported, only '#ROSBAG V2.0\\n'"};
      }
      return ParseFailure(file_.At(0) + "expected the magic '#ROSBAG V2.0\\n', found " + found);
    }

    std::uint64_t position = kMagic.size();
    if (position == bytes.size()) {
      return ParseFailure(file_.At(position) +
                          "expected the bag header record, found the end of the file");
    }
    Result<Record> header = ParseRecord(file_, position);
    if (!header.ok()) return header.error();
    if (Status status = ParseBagHeader(*header); !status.ok()) return status;
    position = header->end;

    while (position < bytes.size()) {
      Result<Record> record = ParseRecord(file_, position);
      if (!record.ok()) return record.error();
      top_level_offsets_.push_back(position);
      Status status;
      switch (record->op) {
        case kOpChunk:
          status = ParseChunk(*record);
          break;
        case kOpIndexData:
          status = ParseIndexData(*record);
          break;
        case kOpConnection:
          status = ParseConnection(file_, *record);
          break;
        case kOpChunkInfo:
          status = ParseChunkInfo(*record);
          break;
        default:
          status = ParseFailure(file_.At(position) +
                                "expected a chunk, index data, connection or chunk info record, "
                                "found " +
                                OpDescription(record->op));
          break;
      }
      if (!status.ok()) return status;
      position = record->end;
    }
    return CheckIndex();
  }

  Status ParseBagHeader(const Record& record) {
    if (record.op != kOpBagHeader) {
      return ParseFailure(file_.At(record.offset) +
                          "expected the bag header record (op 0x03), found " +
                          OpDescription(record.op));
    }
    const FieldReader fields(file_, record, record.fields, "bag header");
    Result<std::uint64_t> index_pos = fields.U64("index_pos");
    if (!index_pos.ok()) return index_pos.error();
    Result<std::uint32_t> conn_count = fields.U32("conn_count");
    if (!conn_count.ok()) return conn_count.error();
    Result<std::uint32_t> chunk_count = fields.U32("chunk_count");
    if (!chunk_count.ok()) return chunk_count.error();
    index_pos_ = *index_pos;
    header_conn_count_ = *conn_count;
    header_chunk_count_ = *chunk_count;
    if (index_pos_ > file_.bytes.size()) {
      return ParseFailure(fields.Prefix() + "index_pos " + std::to_string(index_pos_) +
                          " lies beyond the end of the file (" +
                          std::to_string(file_.bytes.size()) + " bytes): the file is truncated");
    }
    return Status::Ok();
  }

  Status ParseChunk(const Record& record) {
    const FieldReader fields(file_, record, record.fields, "chunk");
    Result<std::string> compression_name = fields.Text("compression");
    if (!compression_name.ok()) return compression_name.error();
    Result<std::uint32_t> size = fields.U32("size");
    if (!size.ok()) return size.error();

    ChunkSummary summary;
    summary.file_offset = record.offset;
    summary.stored_bytes = record.data.size();
    summary.uncompressed_bytes = *size;
    std::span<const std::uint8_t> contents;
    if (*compression_name == "none") {
      summary.compression = Compression::kNone;
      if (*size != record.data.size()) {
        return ParseFailure(fields.Prefix() + "uncompressed chunk declares size " +
                            std::to_string(*size) + ", expected its data length " +
                            std::to_string(record.data.size()));
      }
      contents = record.data;
    } else if (*compression_name == "bz2" || *compression_name == "lz4") {
      summary.compression = *compression_name == "bz2" ? Compression::kBz2 : Compression::kLz4;
      if (*size > options_.max_chunk_bytes) {
        return ParseFailure(fields.Prefix() + "declares " + std::to_string(*size) +
                            " uncompressed bytes, more than the limit of " +
                            std::to_string(options_.max_chunk_bytes) +
                            " (BagOptions::max_chunk_bytes)");
      }
      Result<std::vector<std::uint8_t>> decompressed =
          summary.compression == Compression::kBz2
              ? internal::DecompressBz2(record.data, *size)
              : internal::DecompressLz4Frame(record.data, *size);
      if (!decompressed.ok()) {
        return Error{decompressed.error().code,
                     fields.Prefix() + *compression_name + " data of " +
                         std::to_string(record.data.size()) + " bytes at byte " +
                         std::to_string(record.data_offset) + ": " + decompressed.error().message};
      }
      bag_.decompressed_chunks_.push_back(std::move(*decompressed));
      contents = bag_.decompressed_chunks_.back();
    } else {
      return Error{ErrorCode::kUnsupported, fields.Prefix() + "compression '" +
                                                Escape(*compression_name) +
                                                "' is not supported, expected none, bz2 or lz4"};
    }

    Region chunk;
    chunk.bytes = contents;
    chunk.source_name = file_.source_name;
    chunk.chunk_offset = record.offset;
    chunk.compression = summary.compression;
    chunk.file_offset_of_data = record.data_offset;

    ConnectionCounts& counts = chunk_counts_[record.offset];
    const std::size_t messages_before = bag_.records_.size();
    std::uint64_t position = 0;
    while (position < contents.size()) {
      Result<Record> inner = ParseRecord(chunk, position);
      if (!inner.ok()) return inner.error();
      if (inner->op == kOpConnection) {
        if (Status status = ParseConnection(chunk, *inner); !status.ok()) return status;
      } else if (inner->op == kOpMessageData) {
        const FieldReader inner_fields(chunk, *inner, inner->fields, "message data");
        Result<std::uint32_t> conn = inner_fields.U32("conn");
        if (!conn.ok()) return conn.error();
        Result<Timestamp> time = inner_fields.Time("time");
        if (!time.ok()) return time.error();
        if (!connections_.contains(*conn)) {
          return ParseFailure(inner_fields.Prefix() + "refers to connection " +
                              std::to_string(*conn) +
                              ", which no earlier connection record defines");
        }
        Bag::MessageRecord message;
        message.connection_index = *conn;  // the id until Finish() turns it into an index
        message.receive_time = *time;
        message.data = inner->data;
        message.chunk_offset = record.offset;
        message.offset_in_chunk = position;
        bag_.records_.push_back(message);
        ++counts[*conn];
      } else {
        return ParseFailure(chunk.At(position) +
                            "expected a connection or message data record inside a chunk, "
                            "found " +
                            OpDescription(inner->op));
      }
      position = inner->end;
    }
    summary.message_count = bag_.records_.size() - messages_before;
    bag_.chunks_.push_back(summary);
    last_chunk_offset_ = record.offset;
    return Status::Ok();
  }

  Status ParseConnection(const Region& region, const Record& record) {
    const FieldReader header(region, record, record.fields, "connection");
    Result<std::uint32_t> conn = header.U32("conn");
    if (!conn.ok()) return conn.error();
    Result<std::string> topic = header.Text("topic");
    if (!topic.ok()) return topic.error();

    Result<std::vector<Field>> data_fields =
        ParseFields(region, record.data_offset, record.data.size(), "connection data");
    if (!data_fields.ok()) return data_fields.error();
    const FieldReader data(region, record, *data_fields, "connection data");
    ParsedConnection parsed;
    parsed.connection.id = *conn;
    parsed.connection.topic = std::move(*topic);
    Result<std::string> type = data.Text("type");
    if (!type.ok()) return type.error();
    Result<std::string> md5sum = data.Text("md5sum");
    if (!md5sum.ok()) return md5sum.error();
    Result<std::string> definition = data.Text("message_definition");
    if (!definition.ok()) return definition.error();
    parsed.connection.type = std::move(*type);
    parsed.connection.md5sum = std::move(*md5sum);
    parsed.connection.message_definition = std::move(*definition);
    if (const Field* callerid = FindField(*data_fields, "callerid")) {
      parsed.connection.callerid = std::string(AsText(callerid->value));
    }
    if (const Field* latching = FindField(*data_fields, "latching")) {
      const std::string_view value = AsText(latching->value);
      if (value != "0" && value != "1") {
        return ParseFailure(data.Prefix() + "expected latching=0 or latching=1, found latching=" +
                            Escape(AsText(latching->value)));
      }
      parsed.connection.latching = value == "1";
    }
    parsed.defined_at = region.Where(record.offset);

    const auto existing = connections_.find(*conn);
    if (existing == connections_.end()) {
      connections_.emplace(*conn, std::move(parsed));
      return Status::Ok();
    }
    const Connection& before = existing->second.connection;
    const Connection& now = parsed.connection;
    if (before.topic != now.topic || before.type != now.type || before.md5sum != now.md5sum ||
        before.message_definition != now.message_definition) {
      return ParseFailure(header.Prefix() + "connection " + std::to_string(*conn) + " (" +
                          now.topic + ", " + now.type + ") contradicts its earlier definition (" +
                          before.topic + ", " + before.type + ") at " +
                          existing->second.defined_at);
    }
    return Status::Ok();
  }

  Status ParseIndexData(const Record& record) {
    const FieldReader fields(file_, record, record.fields, "index data");
    Result<std::uint32_t> version = fields.U32("ver");
    if (!version.ok()) return version.error();
    if (*version != kIndexVersion) {
      return ParseFailure(fields.Prefix() +
                          "expected ver=1, found ver=" + std::to_string(*version));
    }
    Result<std::uint32_t> conn = fields.U32("conn");
    if (!conn.ok()) return conn.error();
    Result<std::uint32_t> count = fields.U32("count");
    if (!count.ok()) return count.error();
    if (record.data.size() != std::uint64_t{*count} * kIndexEntryBytes) {
      return ParseFailure(fields.Prefix() + "expected " + std::to_string(*count) + " entries of " +
                          std::to_string(kIndexEntryBytes) + " bytes, found " +
                          std::to_string(record.data.size()) + " bytes of data");
    }
    if (!last_chunk_offset_) {
      return ParseFailure(fields.Prefix() + "index data record before any chunk");
    }
    const ConnectionCounts& counts = chunk_counts_[*last_chunk_offset_];
    const auto found = counts.find(*conn);
    const std::size_t in_chunk = found == counts.end() ? 0 : found->second;
    if (in_chunk != *count) {
      return ParseFailure(fields.Prefix() + "indexes " + std::to_string(*count) +
                          " messages of connection " + std::to_string(*conn) +
                          ", the chunk at byte " + std::to_string(*last_chunk_offset_) + " holds " +
                          std::to_string(in_chunk));
    }
    return Status::Ok();
  }

  Status ParseChunkInfo(const Record& record) {
    const FieldReader fields(file_, record, record.fields, "chunk info");
    Result<std::uint32_t> version = fields.U32("ver");
    if (!version.ok()) return version.error();
    if (*version != kIndexVersion) {
      return ParseFailure(fields.Prefix() +
                          "expected ver=1, found ver=" + std::to_string(*version));
    }
    Result<std::uint64_t> chunk_pos = fields.U64("chunk_pos");
    if (!chunk_pos.ok()) return chunk_pos.error();
    if (Result<Timestamp> start = fields.Time("start_time"); !start.ok()) return start.error();
    if (Result<Timestamp> end = fields.Time("end_time"); !end.ok()) return end.error();
    Result<std::uint32_t> count = fields.U32("count");
    if (!count.ok()) return count.error();
    if (record.data.size() != std::uint64_t{*count} * kChunkInfoEntryBytes) {
      return ParseFailure(fields.Prefix() + "expected " + std::to_string(*count) + " entries of " +
                          std::to_string(kChunkInfoEntryBytes) + " bytes, found " +
                          std::to_string(record.data.size()) + " bytes of data");
    }
    const auto chunk = chunk_counts_.find(*chunk_pos);
    if (chunk == chunk_counts_.end()) {
      return ParseFailure(fields.Prefix() + "chunk_pos " + std::to_string(*chunk_pos) +
                          " is not the offset of a chunk record");
    }
    ConnectionCounts listed;
    for (std::uint32_t i = 0; i < *count; ++i) {
      const std::uint8_t* entry = record.data.data() + std::size_t{i} * kChunkInfoEntryBytes;
      listed[LoadLittleEndian<std::uint32_t>(entry)] += LoadLittleEndian<std::uint32_t>(entry + 4);
    }
    if (listed != chunk->second) {
      return ParseFailure(fields.Prefix() + "its per-connection message counts (" +
                          FormatCounts(listed) + ") differ from the chunk at byte " +
                          std::to_string(*chunk_pos) + " (" + FormatCounts(chunk->second) + ")");
    }
    ++chunk_info_count_;
    return Status::Ok();
  }

  static std::string FormatCounts(const ConnectionCounts& counts) {
    std::string text;
    for (const auto& [conn, count] : counts) {
      if (!text.empty()) text += ", ";
      text += std::to_string(conn) + ": " + std::to_string(count);
    }
    return text.empty() ? "none" : text;
  }

  // Index consistency, for a bag whose index was written (index_pos != 0).
  Status CheckIndex() const {
    if (index_pos_ == 0) return Status::Ok();
    const std::string prefix = file_.At(kMagic.size()) + "bag header: ";
    // index_pos is where the index section starts; a bag without connections has an empty one.
    const bool empty_index = index_pos_ == file_.bytes.size();
    if (!empty_index &&
        !std::binary_search(top_level_offsets_.begin(), top_level_offsets_.end(), index_pos_)) {
      return ParseFailure(prefix + "index_pos " + std::to_string(index_pos_) +
                          " is not the offset of a record");
    }
    if (header_chunk_count_ != bag_.chunks_.size()) {
      return ParseFailure(prefix + "chunk_count is " + std::to_string(header_chunk_count_) +
                          ", the file holds " + std::to_string(bag_.chunks_.size()) + " chunks");
    }
    if (header_conn_count_ != connections_.size()) {
      return ParseFailure(prefix + "conn_count is " + std::to_string(header_conn_count_) +
                          ", the file defines " + std::to_string(connections_.size()) +
                          " connections");
    }
    if (chunk_info_count_ != bag_.chunks_.size()) {
      return ParseFailure(prefix + "the index holds " + std::to_string(chunk_info_count_) +
                          " chunk info records for " + std::to_string(bag_.chunks_.size()) +
                          " chunks");
    }
    return Status::Ok();
  }

  void Finish() {
    std::map<std::uint32_t, std::size_t> index_of_id;
    for (auto& [id, parsed] : connections_) {
      index_of_id[id] = bag_.connections_.size();
      bag_.connections_.push_back(std::move(parsed.connection));
    }
    for (Bag::MessageRecord& record : bag_.records_) {
      record.connection_index = index_of_id.at(static_cast<std::uint32_t>(record.connection_index));
    }
  }

  BagOptions options_;
  Bag bag_;
  Region file_;
  std::map<std::uint32_t, ParsedConnection> connections_;
  std::map<std::uint64_t, ConnectionCounts> chunk_counts_;
  std::optional<std::uint64_t> last_chunk_offset_;
  std::vector<std::uint64_t> top_level_offsets_;
  std::uint64_t index_pos_ = 0;
  std::uint32_t header_conn_count_ = 0;
  std::uint32_t header_chunk_count_ = 0;
  std::size_t chunk_info_count_ = 0;
};

Result<Bag> Bag::Parse(std::vector<std::uint8_t> bytes, std::string source_name,
                       const BagOptions& options) {
  return BagParser(std::move(bytes), std::move(source_name), options).Run();
}

Result<Bag> Bag::Open(const std::filesystem::path& path, const BagOptions& options) {
  Result<std::vector<std::uint8_t>> bytes = io::ReadByteCapture(path);
  if (!bytes.ok()) return bytes.error();
  return Parse(std::move(*bytes), path.string(), options);
}

std::vector<std::string> Bag::Topics() const {
  std::set<std::string> topics;
  for (const Connection& connection : connections_) topics.insert(connection.topic);
  return {topics.begin(), topics.end()};
}

std::vector<BagMessage> Bag::Messages(MessageOrder order,
                                      const std::vector<std::string>& topics) const {
  std::vector<bool> wanted(connections_.size(), topics.empty());
  for (std::size_t i = 0; i < connections_.size(); ++i) {
    if (std::find(topics.begin(), topics.end(), connections_[i].topic) != topics.end()) {
      wanted[i] = true;
    }
  }
  std::vector<BagMessage> messages;
  for (const MessageRecord& record : records_) {
    if (!wanted[record.connection_index]) continue;
    BagMessage message;
    message.connection = &connections_[record.connection_index];
    message.receive_time = record.receive_time;
    message.data = record.data;
    message.chunk_offset = record.chunk_offset;
    message.offset_in_chunk = record.offset_in_chunk;
    messages.push_back(message);
  }
  if (order == MessageOrder::kTime) {
    std::stable_sort(
        messages.begin(), messages.end(),
        [](const BagMessage& a, const BagMessage& b) { return a.receive_time < b.receive_time; });
  }
  return messages;
}

}  // namespace radcal::rosbag

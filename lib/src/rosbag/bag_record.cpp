#include "bag_record.hpp"

#include <algorithm>
#include <cstdio>

#include "little_endian.hpp"

namespace radcal::rosbag::internal {
namespace {

constexpr std::uint32_t kNanosecondsPerSecond = 1'000'000'000;

std::string OpHex(std::uint8_t op) {
  char text[8];
  std::snprintf(text, sizeof(text), "0x%02X", op);
  return text;
}

}  // namespace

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

std::string OpDescription(std::uint8_t op) {
  const std::string name = OpName(op);
  return "op " + OpHex(op) + " (" + (name.starts_with("op ") ? "unknown" : name) + ")";
}

std::string_view AsText(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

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

Error ParseFailure(std::string message) {
  return Error{ErrorCode::kParseError, std::move(message)};
}

std::string Region::Where(std::uint64_t offset) const {
  if (!chunk_offset) return source_name + ": byte " + std::to_string(offset);
  if (compression == Compression::kNone) {
    return source_name + ": byte " + std::to_string(file_offset_of_data + offset) +
           " (in the chunk at byte " + std::to_string(*chunk_offset) + ")";
  }
  return source_name + ": chunk at byte " + std::to_string(*chunk_offset) + " (" +
         ToString(compression) + "), uncompressed byte " + std::to_string(offset);
}

Result<std::vector<Field>> ParseFields(const Region& region, std::span<const std::uint8_t> bytes,
                                       std::uint64_t offset, const char* what) {
  std::vector<Field> fields;
  std::size_t position = 0;
  while (position < bytes.size()) {
    const std::size_t left = bytes.size() - position;
    if (left < 4) {
      return ParseFailure(region.At(offset + position) + "expected a 4-byte field length in the " +
                          what + ", found " + std::to_string(left) + " bytes before its end");
    }
    const std::uint32_t field_length = LoadLittleEndian<std::uint32_t>(&bytes[position]);
    if (field_length > left - 4) {
      return ParseFailure(region.At(offset + position) + what + " field length " +
                          std::to_string(field_length) + " exceeds the " +
                          std::to_string(left - 4) + " bytes left in the " + what);
    }
    const std::span<const std::uint8_t> field = bytes.subspan(position + 4, field_length);
    const auto equals = std::find(field.begin(), field.end(), std::uint8_t{'='});
    if (equals == field.end()) {
      return ParseFailure(region.At(offset + position) + "expected 'name=value' in the " + what +
                          ", found no '=' in a field of " + std::to_string(field_length) +
                          " bytes");
    }
    const auto name_length = static_cast<std::size_t>(equals - field.begin());
    if (name_length == 0) {
      return ParseFailure(region.At(offset + position) +
                          "expected a field name before '=' in the " + what);
    }
    Field parsed{AsText(field.first(name_length)), field.subspan(name_length + 1)};
    for (const Field& earlier : fields) {
      if (earlier.name == parsed.name) {
        return ParseFailure(region.At(offset + position) + "duplicate field '" +
                            std::string(parsed.name) + "' in the " + what);
      }
    }
    fields.push_back(parsed);
    position += 4 + std::size_t{field_length};
  }
  return fields;
}

Result<Record> ReadRecord(const Region& region, std::uint64_t offset, RecordData data) {
  const std::uint64_t size = region.size();
  const std::uint64_t remaining = size - offset;
  std::vector<std::uint8_t> scratch;
  if (remaining < 4) {
    return ParseFailure(region.At(offset) + "expected a 4-byte record header length, found " +
                        std::to_string(remaining) + " bytes before the end of the " +
                        region.Name());
  }
  Result<std::span<const std::uint8_t>> length_bytes = region.source->Read(offset, 4, scratch);
  if (!length_bytes.ok()) return length_bytes.error();
  const std::uint32_t header_length = LoadLittleEndian<std::uint32_t>(length_bytes->data());
  if (header_length > remaining - 4) {
    return ParseFailure(region.At(offset) + "record header length " +
                        std::to_string(header_length) + " exceeds the " +
                        std::to_string(remaining - 4) + " bytes that remain of the " +
                        region.Name());
  }

  Record record;
  record.offset = offset;
  Result<std::span<const std::uint8_t>> header =
      region.source->Read(offset + 4, header_length, record.header_storage);
  if (!header.ok()) return header.error();
  Result<std::vector<Field>> fields = ParseFields(region, *header, offset + 4, "record header");
  if (!fields.ok()) return fields.error();
  record.fields = std::move(*fields);
  const Field* op = FindField(record.fields, "op");
  if (op == nullptr) return ParseFailure(region.At(offset) + "record header has no 'op' field");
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
  Result<std::span<const std::uint8_t>> data_length_bytes =
      region.source->Read(length_offset, 4, scratch);
  if (!data_length_bytes.ok()) return data_length_bytes.error();
  record.data_length = LoadLittleEndian<std::uint32_t>(data_length_bytes->data());
  if (record.data_length > after_header - 4) {
    return ParseFailure(region.At(length_offset) + OpName(record.op) + " record data length " +
                        std::to_string(record.data_length) + " exceeds the " +
                        std::to_string(after_header - 4) + " bytes that remain of the " +
                        region.Name());
  }
  record.data_offset = length_offset + 4;
  record.end = record.data_offset + record.data_length;
  if (data == RecordData::kRead) {
    Result<std::span<const std::uint8_t>> bytes =
        region.source->Read(record.data_offset, record.data_length, record.data_storage);
    if (!bytes.ok()) return bytes.error();
    record.data = *bytes;
  }
  return record;
}

const Field* FindField(const std::vector<Field>& fields, std::string_view name) {
  for (const Field& field : fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

Result<std::span<const std::uint8_t>> FieldReader::Bytes(std::string_view name,
                                                         std::size_t size) const {
  const Field* field = FindField(fields_, name);
  if (field == nullptr) return Missing(name);
  if (field->value.size() != size) {
    return ParseFailure(Prefix() + "expected field '" + std::string(name) + "' of " +
                        std::to_string(size) + " bytes, found " +
                        std::to_string(field->value.size()) + " bytes");
  }
  return field->value;
}

Result<std::uint32_t> FieldReader::U32(std::string_view name) const {
  Result<std::span<const std::uint8_t>> bytes = Bytes(name, 4);
  if (!bytes.ok()) return bytes.error();
  return LoadLittleEndian<std::uint32_t>(bytes->data());
}

Result<std::uint64_t> FieldReader::U64(std::string_view name) const {
  Result<std::span<const std::uint8_t>> bytes = Bytes(name, 8);
  if (!bytes.ok()) return bytes.error();
  return LoadLittleEndian<std::uint64_t>(bytes->data());
}

Result<Timestamp> FieldReader::Time(std::string_view name) const {
  Result<std::span<const std::uint8_t>> bytes = Bytes(name, 8);
  if (!bytes.ok()) return bytes.error();
  const std::uint32_t sec = LoadLittleEndian<std::uint32_t>(bytes->data());
  const std::uint32_t nsec = LoadLittleEndian<std::uint32_t>(bytes->data() + 4);
  if (nsec >= kNanosecondsPerSecond) {
    return ParseFailure(Prefix() + "field '" + std::string(name) + "' has " + std::to_string(nsec) +
                        " nanoseconds, expected fewer than 1e9");
  }
  return Timestamp(std::int64_t{sec} * kNanosecondsPerSecond + nsec);
}

Result<std::string> FieldReader::Text(std::string_view name) const {
  const Field* field = FindField(fields_, name);
  if (field == nullptr) return Missing(name);
  return std::string(AsText(field->value));
}

Error FieldReader::Missing(std::string_view name) const {
  return ParseFailure(Prefix() + "missing field '" + std::string(name) + "'");
}

}  // namespace radcal::rosbag::internal

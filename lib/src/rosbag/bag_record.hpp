// The record layer of a ROS1 bag (format 2.0, see bag.hpp): a record is {u32 header_len,
// header, u32 data_len, data}, its header a list of {u32 field_len, "name=value"} fields with a
// one-byte `op`. The same parser reads the records of the file (the bag header, chunks, index
// data, the index section) and those inside one chunk's uncompressed data, and names every
// position the way the user can find it: "source: byte N" in the file, "source: chunk at byte C
// (lz4), uncompressed byte M" inside a compressed chunk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "byte_source.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/rosbag/chunk_summary.hpp"

namespace radcal::rosbag::internal {

inline constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
inline constexpr std::string_view kMagicPrefix = "#ROSBAG V";

inline constexpr std::uint8_t kOpMessageData = 0x02;
inline constexpr std::uint8_t kOpBagHeader = 0x03;
inline constexpr std::uint8_t kOpIndexData = 0x04;
inline constexpr std::uint8_t kOpChunk = 0x05;
inline constexpr std::uint8_t kOpChunkInfo = 0x06;
inline constexpr std::uint8_t kOpConnection = 0x07;

inline constexpr std::uint32_t kIndexVersion = 1;
inline constexpr std::size_t kIndexEntryBytes = 12;     // u32 sec, u32 nsec, u32 offset
inline constexpr std::size_t kChunkInfoEntryBytes = 8;  // u32 conn, u32 count

/// "index data", or "op 0x01" for an op the format does not define.
std::string OpName(std::uint8_t op);
/// "op 0x04 (index data)", or "op 0x01 (unknown)".
std::string OpDescription(std::uint8_t op);

std::string_view AsText(std::span<const std::uint8_t> bytes);
/// Printable form of bytes for messages: ASCII as is, everything else as \xNN.
std::string Escape(std::string_view bytes);

Error ParseFailure(std::string message);

/// A run of records (the file, or one chunk's uncompressed data) and how to name positions in it.
struct Region {
  const ByteSource* source = nullptr;
  std::string source_name;
  /// Set for a chunk: its record's offset in the file and its compression.
  std::optional<std::uint64_t> chunk_offset;
  Compression compression = Compression::kNone;
  /// For an uncompressed chunk, where its data starts in the file (so positions name file bytes).
  std::uint64_t file_offset_of_data = 0;

  std::uint64_t size() const { return source->size(); }
  /// "source: byte N", naming file bytes wherever the position has one.
  std::string Where(std::uint64_t offset) const;
  std::string At(std::uint64_t offset) const { return Where(offset) + ": "; }
  const char* Name() const { return chunk_offset ? "chunk" : "file"; }
};

struct Field {
  std::string_view name;
  std::span<const std::uint8_t> value;
};

/// One record. Its fields and data are views into the region's memory or into the record's own
/// storage (a file region), so a Record moves but is never copied.
struct Record {
  Record() = default;
  Record(Record&&) noexcept = default;
  Record& operator=(Record&&) noexcept = default;
  Record(const Record&) = delete;
  Record& operator=(const Record&) = delete;
  ~Record() = default;

  std::uint64_t offset = 0;  // of the record in its region
  std::uint8_t op = 0;
  std::vector<Field> fields;
  std::uint64_t data_offset = 0;
  std::uint32_t data_length = 0;
  /// The data, when it was read (RecordData::kRead); empty otherwise.
  std::span<const std::uint8_t> data;
  std::uint64_t end = 0;

  std::vector<std::uint8_t> header_storage;
  std::vector<std::uint8_t> data_storage;
};

enum class RecordData { kRead, kSkip };

/// Parses the record at `offset`, every length checked against what remains of the region
/// before anything is read; its data is read only when asked for.
Result<Record> ReadRecord(const Region& region, std::uint64_t offset, RecordData data);

/// Parses {u32 length, "name=value"} fields filling exactly `bytes`, which start at
/// `offset` of the region.
Result<std::vector<Field>> ParseFields(const Region& region, std::span<const std::uint8_t> bytes,
                                       std::uint64_t offset, const char* what);

const Field* FindField(const std::vector<Field>& fields, std::string_view name);

/// Reads required fields of one record (or of a connection's field list) with uniform errors.
class FieldReader {
 public:
  FieldReader(const Region& region, const Record& record, const std::vector<Field>& fields,
              std::string what)
      : region_(region), record_(record), fields_(fields), what_(std::move(what)) {}

  Result<std::span<const std::uint8_t>> Bytes(std::string_view name, std::size_t size) const;
  Result<std::uint32_t> U32(std::string_view name) const;
  Result<std::uint64_t> U64(std::string_view name) const;
  /// ros::Time: u32 seconds then u32 nanoseconds (fewer than 1e9).
  Result<Timestamp> Time(std::string_view name) const;
  Result<std::string> Text(std::string_view name) const;

  /// "source: byte N: chunk info: "
  std::string Prefix() const { return region_.At(record_.offset) + what_ + ": "; }

 private:
  Error Missing(std::string_view name) const;

  const Region& region_;
  const Record& record_;
  const std::vector<Field>& fields_;
  std::string what_;
};

}  // namespace radcal::rosbag::internal

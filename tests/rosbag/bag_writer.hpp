// BagWriter: writes small ROS1 bags (format 2.0) for the tests, laid out as rosbag record does
// (magic, a bag header padded to 4096 bytes, chunks each followed by its index data records,
// then at index_pos the connection records and one chunk info record per chunk), with chunks
// stored uncompressed, bz2 or lz4 (an LZ4 frame as roslz4 writes it: independent blocks, content
// checksum). Test code only: radcal reads bags, it does not record them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/rosbag/chunk_summary.hpp"

namespace radcal::rosbag::testing {

struct TestConnection {
  std::uint32_t id = 0;
  std::string topic;
  std::string type;
  std::string md5sum;
  std::string message_definition;
  std::string callerid;
  bool latching = false;
};

struct TestMessage {
  std::uint32_t conn = 0;
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;
  std::vector<std::uint8_t> data;
};

struct BagLayout {
  Compression compression = Compression::kNone;
  /// When set, chunk i is stored with chunk_compressions[i % size] instead of `compression`.
  std::vector<Compression> chunk_compressions;
  std::size_t messages_per_chunk = 4;
  /// false writes index_pos = 0 and no index, like a recording that was never closed.
  bool write_index = true;
};

struct WrittenBag {
  std::vector<std::uint8_t> bytes;
  std::vector<std::uint64_t> chunk_offsets;
  std::uint64_t index_pos = 0;
};

WrittenBag WriteBag(const std::vector<TestConnection>& connections,
                    const std::vector<TestMessage>& messages, const BagLayout& layout);

/// Pieces for hand-made malformed bags.
std::vector<std::uint8_t> HeaderField(std::string_view name, std::span<const std::uint8_t> value);
std::vector<std::uint8_t> HeaderField(std::string_view name, std::string_view value);
std::vector<std::uint8_t> U32Bytes(std::uint32_t value);
std::vector<std::uint8_t> U64Bytes(std::uint64_t value);
/// {u32 header_len, fields..., u32 data_len, data}.
std::vector<std::uint8_t> MakeRecord(const std::vector<std::vector<std::uint8_t>>& fields,
                                     std::span<const std::uint8_t> data);
/// The magic and an unindexed bag header (index_pos 0), padded as rosbag pads it.
std::vector<std::uint8_t> BagPrologue();

/// Offset of the first occurrence of `needle` at or after `from`, or std::string::npos.
std::size_t FindBytes(std::span<const std::uint8_t> haystack, std::string_view needle,
                      std::size_t from = 0);

}  // namespace radcal::rosbag::testing

#include "bag_writer.hpp"

#include <bzlib.h>
#include <lz4frame.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>

namespace radcal::rosbag::testing {
namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr std::size_t kBagHeaderRecordBytes = 4096;

void Append(std::vector<std::uint8_t>& out, std::span<const std::uint8_t> bytes) {
  out.insert(out.end(), bytes.begin(), bytes.end());
}

std::vector<std::uint8_t> Op(std::uint8_t op) {
  return HeaderField("op", {&op, 1});
}

std::vector<std::uint8_t> TimeBytes(std::uint32_t sec, std::uint32_t nsec) {
  std::vector<std::uint8_t> bytes = U32Bytes(sec);
  Append(bytes, U32Bytes(nsec));
  return bytes;
}

std::vector<std::uint8_t> ConnectionRecord(const TestConnection& c) {
  std::vector<std::uint8_t> data;
  Append(data, HeaderField("topic", c.topic));
  Append(data, HeaderField("type", c.type));
  Append(data, HeaderField("md5sum", c.md5sum));
  Append(data, HeaderField("message_definition", c.message_definition));
  if (!c.callerid.empty()) Append(data, HeaderField("callerid", c.callerid));
  Append(data, HeaderField("latching", c.latching ? "1" : "0"));
  return MakeRecord({Op(0x07), HeaderField("conn", U32Bytes(c.id)), HeaderField("topic", c.topic)},
                    data);
}

std::vector<std::uint8_t> Compress(std::span<const std::uint8_t> raw, Compression compression) {
  switch (compression) {
    case Compression::kNone:
      return {raw.begin(), raw.end()};
    case Compression::kBz2: {
      // bzip2's documented bound: 1 % larger plus 600 bytes.
      auto capacity = static_cast<unsigned int>(raw.size() + raw.size() / 100 + 600);
      std::vector<std::uint8_t> out(capacity);
      std::vector<char> source(raw.begin(), raw.end());
      if (BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &capacity, source.data(),
                                   static_cast<unsigned int>(source.size()), 9, 0, 30) != BZ_OK) {
        std::abort();
      }
      out.resize(capacity);
      return out;
    }
    case Compression::kLz4: {
      LZ4F_preferences_t preferences{};
      preferences.frameInfo.blockMode = LZ4F_blockIndependent;
      preferences.frameInfo.contentChecksumFlag = LZ4F_contentChecksumEnabled;
      preferences.frameInfo.blockSizeID = LZ4F_max64KB;
      std::vector<std::uint8_t> out(LZ4F_compressFrameBound(raw.size(), &preferences));
      const std::size_t size =
          LZ4F_compressFrame(out.data(), out.size(), raw.data(), raw.size(), &preferences);
      if (LZ4F_isError(size)) std::abort();
      out.resize(size);
      return out;
    }
  }
  std::abort();
}

const char* CompressionName(Compression compression) {
  return ToString(compression);
}

}  // namespace

std::vector<std::uint8_t> U32Bytes(std::uint32_t value) {
  return {static_cast<std::uint8_t>(value), static_cast<std::uint8_t>(value >> 8),
          static_cast<std::uint8_t>(value >> 16), static_cast<std::uint8_t>(value >> 24)};
}

std::vector<std::uint8_t> U64Bytes(std::uint64_t value) {
  std::vector<std::uint8_t> bytes = U32Bytes(static_cast<std::uint32_t>(value));
  Append(bytes, U32Bytes(static_cast<std::uint32_t>(value >> 32)));
  return bytes;
}

std::vector<std::uint8_t> HeaderField(std::string_view name, std::span<const std::uint8_t> value) {
  std::vector<std::uint8_t> field =
      U32Bytes(static_cast<std::uint32_t>(name.size() + 1 + value.size()));
  field.insert(field.end(), name.begin(), name.end());
  field.push_back('=');
  Append(field, value);
  return field;
}

std::vector<std::uint8_t> HeaderField(std::string_view name, std::string_view value) {
  return HeaderField(name, std::span<const std::uint8_t>(
                               reinterpret_cast<const std::uint8_t*>(value.data()), value.size()));
}

std::vector<std::uint8_t> MakeRecord(const std::vector<std::vector<std::uint8_t>>& fields,
                                     std::span<const std::uint8_t> data) {
  std::vector<std::uint8_t> header;
  for (const auto& field : fields) Append(header, field);
  std::vector<std::uint8_t> record = U32Bytes(static_cast<std::uint32_t>(header.size()));
  Append(record, header);
  Append(record, U32Bytes(static_cast<std::uint32_t>(data.size())));
  Append(record, data);
  return record;
}

namespace {

std::vector<std::uint8_t> BagHeaderRecord(std::uint64_t index_pos, std::uint32_t conn_count,
                                          std::uint32_t chunk_count) {
  const std::vector<std::vector<std::uint8_t>> fields = {
      Op(0x03), HeaderField("index_pos", U64Bytes(index_pos)),
      HeaderField("conn_count", U32Bytes(conn_count)),
      HeaderField("chunk_count", U32Bytes(chunk_count))};
  const std::size_t unpadded = MakeRecord(fields, {}).size();
  // rosbag pads the header record with spaces to 4096 bytes so it can be rewritten in place.
  const std::vector<std::uint8_t> padding(kBagHeaderRecordBytes - unpadded, ' ');
  return MakeRecord(fields, padding);
}

}  // namespace

std::vector<std::uint8_t> BagPrologue() {
  std::vector<std::uint8_t> bytes(kMagic.begin(), kMagic.end());
  Append(bytes, BagHeaderRecord(0, 0, 0));
  return bytes;
}

WrittenBag WriteBag(const std::vector<TestConnection>& connections,
                    const std::vector<TestMessage>& messages, const BagLayout& layout) {
  std::map<std::uint32_t, const TestConnection*> by_id;
  for (const TestConnection& c : connections) by_id[c.id] = &c;

  WrittenBag bag;
  const std::uint64_t body_start = kMagic.size() + kBagHeaderRecordBytes;
  std::vector<std::uint8_t> body;
  std::set<std::uint32_t> written;
  struct ChunkInfo {
    std::uint64_t offset;
    std::uint32_t start_sec, start_nsec, end_sec, end_nsec;
    std::map<std::uint32_t, std::uint32_t> counts;
  };
  std::vector<ChunkInfo> infos;
  for (std::size_t first = 0; first < messages.size(); first += layout.messages_per_chunk) {
    const std::size_t last = std::min(messages.size(), first + layout.messages_per_chunk);
    std::vector<std::uint8_t> raw;
    std::map<std::uint32_t, std::vector<std::uint8_t>> index;  // conn -> entries
    ChunkInfo info{body_start + body.size(), ~0U, ~0U, 0, 0, {}};
    for (std::size_t i = first; i < last; ++i) {
      const TestMessage& m = messages[i];
      if (written.insert(m.conn).second) Append(raw, ConnectionRecord(*by_id.at(m.conn)));
      Append(index[m.conn], TimeBytes(m.sec, m.nsec));
      Append(index[m.conn], U32Bytes(static_cast<std::uint32_t>(raw.size())));
      Append(raw, MakeRecord({Op(0x02), HeaderField("conn", U32Bytes(m.conn)),
                              HeaderField("time", TimeBytes(m.sec, m.nsec))},
                             m.data));
      ++info.counts[m.conn];
      if (std::pair(m.sec, m.nsec) < std::pair(info.start_sec, info.start_nsec)) {
        info.start_sec = m.sec;
        info.start_nsec = m.nsec;
      }
      if (std::pair(m.sec, m.nsec) > std::pair(info.end_sec, info.end_nsec)) {
        info.end_sec = m.sec;
        info.end_nsec = m.nsec;
      }
    }
    const Compression compression =
        layout.chunk_compressions.empty()
            ? layout.compression
            : layout.chunk_compressions[infos.size() % layout.chunk_compressions.size()];
    bag.chunk_offsets.push_back(info.offset);
    Append(body, MakeRecord({Op(0x05), HeaderField("compression", CompressionName(compression)),
                             HeaderField("size", U32Bytes(static_cast<std::uint32_t>(raw.size())))},
                            Compress(raw, compression)));
    if (layout.write_index) {
      for (const auto& [conn, entries] : index) {
        Append(body, MakeRecord({Op(0x04), HeaderField("ver", U32Bytes(1)),
                                 HeaderField("conn", U32Bytes(conn)),
                                 HeaderField("count", U32Bytes(info.counts[conn]))},
                                entries));
      }
    }
    infos.push_back(std::move(info));
  }
  if (layout.write_index) {
    bag.index_pos = body_start + body.size();
    for (const auto& [id, connection] : by_id) Append(body, ConnectionRecord(*connection));
    for (const ChunkInfo& info : infos) {
      std::vector<std::uint8_t> data;
      for (const auto& [conn, count] : info.counts) {
        Append(data, U32Bytes(conn));
        Append(data, U32Bytes(count));
      }
      Append(body,
             MakeRecord(
                 {Op(0x06), HeaderField("ver", U32Bytes(1)),
                  HeaderField("chunk_pos", U64Bytes(info.offset)),
                  HeaderField("start_time", TimeBytes(info.start_sec, info.start_nsec)),
                  HeaderField("end_time", TimeBytes(info.end_sec, info.end_nsec)),
                  HeaderField("count", U32Bytes(static_cast<std::uint32_t>(info.counts.size())))},
                 data));
    }
  }
  bag.bytes.assign(kMagic.begin(), kMagic.end());
  Append(bag.bytes, layout.write_index
                        ? BagHeaderRecord(bag.index_pos, static_cast<std::uint32_t>(by_id.size()),
                                          static_cast<std::uint32_t>(infos.size()))
                        : BagHeaderRecord(0, 0, 0));
  Append(bag.bytes, body);
  return bag;
}

std::size_t FindBytes(std::span<const std::uint8_t> haystack, std::string_view needle,
                      std::size_t from) {
  if (from > haystack.size()) return std::string::npos;
  const auto found = std::search(haystack.begin() + static_cast<std::ptrdiff_t>(from),
                                 haystack.end(), needle.begin(), needle.end());
  return found == haystack.end() ? std::string::npos
                                 : static_cast<std::size_t>(found - haystack.begin());
}

}  // namespace radcal::rosbag::testing

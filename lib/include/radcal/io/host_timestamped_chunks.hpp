// The host-timestamped chunk container: a UART capture that remembers when each piece arrived.
//
// Some recorders (the e-scooter AWR1843 capture among them) store the radar's UART bytes as
// fixed-size records [u64 little-endian host time in ms since the Unix epoch][1024 raw bytes]. The
// records cut packets anywhere, exactly like reads from a port, so replaying them means feeding
// each record to a streaming decoder with its host time as the arrival of the record's first byte
// (ti_mmwave::ReplayHostTimestampedChunks does that for the TI UART stream). The
// recorder's millisecond stamps are taken when its read returned, so they are late by up to one
// record's line time (1024 bytes = 11 ms at 921600 baud) and quantised to 1 ms;
// ti_mmwave::CpuCycleClock removes that jitter where the packets carry timeCpuCycles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"

namespace radcal::io {

inline constexpr std::size_t kHostChunkPayloadSize = 1024;
inline constexpr std::size_t kHostChunkRecordSize = 8 + kHostChunkPayloadSize;

struct HostTimestampedChunk {
  Timestamp host_time;                  // ms since the epoch, as nanoseconds
  std::span<const std::uint8_t> bytes;  // valid until the next call to Next()
};

class HostTimestampedChunkReader {
 public:
  /// Errors: kNotFound, kIoError (message names the path).
  static Result<HostTimestampedChunkReader> Open(const std::filesystem::path& path);

  /// Reads from a stream the caller keeps alive; `source_name` names it in messages.
  HostTimestampedChunkReader(std::istream& in, std::string_view source_name);

  /// The next record, std::nullopt after the last one. Errors: kParseError for a partial trailing
  /// record (with its offset), kIoError if the stream fails.
  Result<std::optional<HostTimestampedChunk>> Next();

  std::uint64_t records_read() const { return records_read_; }

 private:
  HostTimestampedChunkReader(std::unique_ptr<std::ifstream> file, std::string source_name);

  std::unique_ptr<std::ifstream> owned_file_;
  std::istream* in_;
  std::string source_name_;
  std::vector<std::uint8_t> record_;
  std::uint64_t records_read_ = 0;
};

}  // namespace radcal::io

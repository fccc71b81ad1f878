#include "radcal/io/host_timestamped_chunks.hpp"

#include <bit>
#include <cstring>
#include <system_error>
#include <utility>

namespace radcal::io {

Result<HostTimestampedChunkReader> HostTimestampedChunkReader::Open(
    const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return Error{ErrorCode::kNotFound, path.string() + ": no such file"};
  }
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file) return Error{ErrorCode::kIoError, path.string() + ": cannot open for reading"};
  return HostTimestampedChunkReader(std::move(file), path.string());
}

HostTimestampedChunkReader::HostTimestampedChunkReader(std::istream& in,
                                                       std::string_view source_name)
    : in_(&in), source_name_(source_name), record_(kHostChunkRecordSize) {}

HostTimestampedChunkReader::HostTimestampedChunkReader(std::unique_ptr<std::ifstream> file,
                                                       std::string source_name)
    : owned_file_(std::move(file)),
      in_(owned_file_.get()),
      source_name_(std::move(source_name)),
      record_(kHostChunkRecordSize) {}

Result<std::optional<HostTimestampedChunk>> HostTimestampedChunkReader::Next() {
  in_->read(reinterpret_cast<char*>(record_.data()), static_cast<std::streamsize>(record_.size()));
  const auto got = static_cast<std::size_t>(in_->gcount());
  if (got == 0 && in_->eof()) return std::optional<HostTimestampedChunk>();
  if (got < record_.size()) {
    if (in_->bad()) {
      return Error{ErrorCode::kIoError,
                   source_name_ + ": read failed in record " + std::to_string(records_read_)};
    }
    return Error{ErrorCode::kParseError, source_name_ + ": offset " +
                                             std::to_string(records_read_ * record_.size()) +
                                             ": partial record of " + std::to_string(got) +
                                             " bytes, expected " + std::to_string(record_.size())};
  }
  std::uint64_t host_ms = 0;
  static_assert(std::endian::native == std::endian::little, "the stamps are read as stored");
  std::memcpy(&host_ms, record_.data(), sizeof host_ms);
  if (host_ms > static_cast<std::uint64_t>(INT64_MAX / 1'000'000)) {
    return Error{ErrorCode::kParseError, source_name_ + ": record " +
                                             std::to_string(records_read_) + ": host time " +
                                             std::to_string(host_ms) + " ms is out of range"};
  }
  ++records_read_;
  return std::optional<HostTimestampedChunk>(
      HostTimestampedChunk{Timestamp(static_cast<std::int64_t>(host_ms) * 1'000'000),
                           std::span<const std::uint8_t>(record_).subspan(sizeof host_ms)});
}

}  // namespace radcal::io

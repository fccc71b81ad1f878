#include "radcal/io/chunked_byte_reader.hpp"

#include <cassert>

#include "text_input.hpp"

namespace radcal::io {

Result<ChunkedByteReader> ChunkedByteReader::Open(const std::filesystem::path& path,
                                                  std::size_t chunk_size) {
  Result<std::ifstream> file = internal::OpenForReading(path);
  if (!file.ok()) return file.error();
  return ChunkedByteReader(std::make_unique<std::ifstream>(std::move(file).value()), path.string(),
                           chunk_size);
}

ChunkedByteReader::ChunkedByteReader(std::istream& in, std::string_view source_name,
                                     std::size_t chunk_size)
    : in_(&in), source_name_(source_name), buffer_(chunk_size) {
  assert(chunk_size > 0);
}

ChunkedByteReader::ChunkedByteReader(std::unique_ptr<std::ifstream> file, std::string source_name,
                                     std::size_t chunk_size)
    : owned_file_(std::move(file)),
      in_(owned_file_.get()),
      source_name_(std::move(source_name)),
      buffer_(chunk_size) {
  assert(chunk_size > 0);
}

Result<std::span<const std::uint8_t>> ChunkedByteReader::Next() {
  // Loop because a stream may deliver fewer bytes than asked without being at its end.
  std::size_t filled = 0;
  while (filled < buffer_.size() && in_->good()) {
    in_->read(reinterpret_cast<char*>(buffer_.data() + filled),
              static_cast<std::streamsize>(buffer_.size() - filled));
    filled += static_cast<std::size_t>(in_->gcount());
  }
  if (in_->bad()) {
    return Error{ErrorCode::kIoError,
                 source_name_ + ": read error after byte " + std::to_string(offset_ + filled)};
  }
  offset_ += filled;
  return std::span<const std::uint8_t>(buffer_.data(), filled);
}

}  // namespace radcal::io

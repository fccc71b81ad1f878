// ChunkedByteReader: a byte stream cut into fixed-size pieces, for feeding streaming decoders.
//
// A decoder that is fed a whole capture at once never exercises the code path where a packet is
// split across two reads, which is the normal case on a serial port. Reading a capture in chunks
// of a chosen size (1 byte, 7 bytes, the UART driver's buffer size) does. Every chunk has exactly
// chunk_size bytes except the last, which holds what is left; after it Next() returns an empty
// span, and keeps doing so. A chunk stays valid until the next call to Next().
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"

namespace radcal::io {

class ChunkedByteReader {
 public:
  /// Opens a file. chunk_size must be > 0 (asserted). Errors: kNotFound, kIoError.
  static Result<ChunkedByteReader> Open(const std::filesystem::path& path, std::size_t chunk_size);

  /// Reads from a stream that the caller keeps alive for the reader's lifetime.
  ChunkedByteReader(std::istream& in, std::string_view source_name, std::size_t chunk_size);

  /// The next chunk (see above), or kIoError if the stream failed.
  Result<std::span<const std::uint8_t>> Next();

  /// Bytes handed out so far: the offset of the next chunk in the capture.
  std::uint64_t offset() const { return offset_; }
  std::size_t chunk_size() const { return buffer_.size(); }

 private:
  ChunkedByteReader(std::unique_ptr<std::ifstream> file, std::string source_name,
                    std::size_t chunk_size);

  std::unique_ptr<std::ifstream> owned_file_;  // set when Open() created the stream
  std::istream* in_;
  std::string source_name_;
  std::vector<std::uint8_t> buffer_;
  std::uint64_t offset_ = 0;
};

}  // namespace radcal::io

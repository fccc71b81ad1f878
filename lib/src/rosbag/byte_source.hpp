// ByteSource: the bytes of a bag, read where the reader asks for them.
//
// A bag is read by position: its header, its index at the end, then one chunk at a time. A file
// is read with pread, so an hour of recording costs no more memory than the record being looked
// at; bytes already in memory (a test, a fuzzer input) are handed out as views without a copy.
// The caller checks every range against size() before it reads, so a read past the end is a
// programmer error for memory and an I/O error for a file that shrank while it was read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "radcal/core/result.hpp"

namespace radcal::rosbag::internal {

class ByteSource {
 public:
  virtual ~ByteSource() = default;

  virtual std::uint64_t size() const = 0;

  /// Bytes [offset, offset + length): a view into memory the source holds, or `storage` filled
  /// from the file (the view then points into `storage` and lives as long as its buffer does).
  virtual Result<std::span<const std::uint8_t>> Read(std::uint64_t offset, std::size_t length,
                                                     std::vector<std::uint8_t>& storage) const = 0;
};

/// Opens a file for reading. Errors: kNotFound, kIoError (the message names the path).
Result<std::shared_ptr<const ByteSource>> OpenFileByteSource(const std::filesystem::path& path);

/// Bytes owned in memory.
std::shared_ptr<const ByteSource> MakeMemoryByteSource(std::vector<std::uint8_t> bytes);

/// A view of bytes that the caller keeps alive for as long as the source is used.
std::unique_ptr<const ByteSource> MakeViewByteSource(std::span<const std::uint8_t> bytes);

}  // namespace radcal::rosbag::internal

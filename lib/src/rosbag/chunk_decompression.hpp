// Decompression of bag chunks (bz2 through libbz2, lz4 frames through liblz4's LZ4F API).
//
// Both functions produce exactly `declared_size` bytes or fail: a stream that ends early, one
// that would produce more, a corrupt stream, a failed checksum and bytes after the end of the
// stream are errors. The output buffer grows with the output actually produced, so a corrupt
// `declared_size` costs no more memory than the stream really expands to (and never more than
// declared_size + 1 bytes). Error messages carry no location; the caller prefixes it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "radcal/core/result.hpp"

namespace radcal::rosbag::internal {

Result<std::vector<std::uint8_t>> DecompressBz2(std::span<const std::uint8_t> stored,
                                                std::uint64_t declared_size);

Result<std::vector<std::uint8_t>> DecompressLz4Frame(std::span<const std::uint8_t> stored,
                                                     std::uint64_t declared_size);

}  // namespace radcal::rosbag::internal

#include "chunk_decompression.hpp"

#include <bzlib.h>
#include <lz4frame.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>

namespace radcal::rosbag::internal {
namespace {

Error Fail(std::string message) {
  return Error{ErrorCode::kParseError, std::move(message)};
}

// Output buffer that grows geometrically up to declared_size + 1: one byte beyond the declared
// size is room to notice a stream that expands to more than it should.
class GrowingOutput {
 public:
  GrowingOutput(std::size_t stored_size, std::uint64_t declared_size) : limit_(declared_size + 1) {
    constexpr std::uint64_t kMinimumStart = 64 * 1024;
    const std::uint64_t start =
        std::min<std::uint64_t>(limit_, std::max<std::uint64_t>(kMinimumStart, 4 * stored_size));
    bytes_.resize(static_cast<std::size_t>(start));
  }

  /// Free room after `used` bytes, growing first if there is none; false at the limit.
  bool EnsureRoom(std::size_t used) {
    if (used < bytes_.size()) return true;
    if (bytes_.size() >= limit_) return false;
    bytes_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(limit_, 2 * bytes_.size())));
    return true;
  }

  std::uint8_t* data() { return bytes_.data(); }
  std::size_t size() const { return bytes_.size(); }

  std::vector<std::uint8_t> Take(std::size_t used) {
    bytes_.resize(used);
    bytes_.shrink_to_fit();
    return std::move(bytes_);
  }

 private:
  std::uint64_t limit_;
  std::vector<std::uint8_t> bytes_;
};

std::string TooLarge(std::uint64_t declared_size) {
  return "decompresses to more than the declared size of " + std::to_string(declared_size) +
         " bytes";
}

std::string TooSmall(std::size_t produced, std::uint64_t declared_size) {
  return "decompresses to " + std::to_string(produced) + " bytes, expected the declared size of " +
         std::to_string(declared_size);
}

}  // namespace

Result<std::vector<std::uint8_t>> DecompressBz2(std::span<const std::uint8_t> stored,
                                                std::uint64_t declared_size) {
  // libbz2 counts input and output in unsigned int; a record's data length is a u32 as well.
  if (stored.size() > std::numeric_limits<unsigned int>::max()) {
    return Fail("bz2 data of " + std::to_string(stored.size()) + " bytes is too large");
  }
  bz_stream stream{};
  if (BZ2_bzDecompressInit(&stream, 0, 0) != BZ_OK) {
    return Error{ErrorCode::kIoError, "libbz2 could not start a decompression"};
  }
  const std::unique_ptr<bz_stream, int (*)(bz_stream*)> cleanup(&stream, BZ2_bzDecompressEnd);
  // libbz2 never writes through next_in; its interface is simply not const-correct.
  stream.next_in = const_cast<char*>(reinterpret_cast<const char*>(stored.data()));
  stream.avail_in = static_cast<unsigned int>(stored.size());

  GrowingOutput output(stored.size(), declared_size);
  std::size_t used = 0;
  while (true) {
    if (!output.EnsureRoom(used)) return Fail(TooLarge(declared_size));
    const std::size_t room =
        std::min<std::size_t>(output.size() - used, std::numeric_limits<unsigned int>::max());
    stream.next_out = reinterpret_cast<char*>(output.data() + used);
    stream.avail_out = static_cast<unsigned int>(room);
    const int status = BZ2_bzDecompress(&stream);
    used += room - stream.avail_out;
    if (status == BZ_STREAM_END) break;
    if (status != BZ_OK) {
      return Fail("corrupt bz2 data (libbz2 error " + std::to_string(status) + ") after " +
                  std::to_string(stored.size() - stream.avail_in) + " of " +
                  std::to_string(stored.size()) + " stored bytes");
    }
    if (stream.avail_in == 0 && stream.avail_out != 0) {
      return Fail("bz2 stream ends before its end-of-stream marker (truncated)");
    }
  }
  if (used > declared_size) return Fail(TooLarge(declared_size));
  if (used != declared_size) return Fail(TooSmall(used, declared_size));
  if (stream.avail_in != 0) {
    return Fail(std::to_string(stream.avail_in) + " bytes follow the end of the bz2 stream");
  }
  return output.Take(used);
}

Result<std::vector<std::uint8_t>> DecompressLz4Frame(std::span<const std::uint8_t> stored,
                                                     std::uint64_t declared_size) {
  LZ4F_dctx* raw_context = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw_context, LZ4F_VERSION))) {
    return Error{ErrorCode::kIoError, "liblz4 could not start a decompression"};
  }
  const std::unique_ptr<LZ4F_dctx, LZ4F_errorCode_t (*)(LZ4F_dctx*)> context(
      raw_context, LZ4F_freeDecompressionContext);

  GrowingOutput output(stored.size(), declared_size);
  std::size_t used = 0;
  std::size_t consumed = 0;
  while (true) {
    if (!output.EnsureRoom(used)) return Fail(TooLarge(declared_size));
    std::size_t produced = output.size() - used;
    std::size_t taken = stored.size() - consumed;
    const std::size_t hint = LZ4F_decompress(context.get(), output.data() + used, &produced,
                                             stored.data() + consumed, &taken, nullptr);
    used += produced;
    consumed += taken;
    if (LZ4F_isError(hint)) {
      return Fail(std::string("corrupt lz4 frame (") + LZ4F_getErrorName(hint) + ") after " +
                  std::to_string(consumed) + " of " + std::to_string(stored.size()) +
                  " stored bytes");
    }
    if (hint == 0) break;  // the frame is complete and its checksum verified
    if (consumed == stored.size() && produced == 0) {
      return Fail("lz4 frame ends before its end mark (truncated)");
    }
  }
  if (used > declared_size) return Fail(TooLarge(declared_size));
  if (used != declared_size) return Fail(TooSmall(used, declared_size));
  if (consumed != stored.size()) {
    return Fail(std::to_string(stored.size() - consumed) +
                " bytes follow the end of the lz4 frame");
  }
  return output.Take(used);
}

}  // namespace radcal::rosbag::internal

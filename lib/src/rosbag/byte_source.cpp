#include "byte_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <utility>

#include "radcal/io/atomic_file.hpp"

namespace radcal::rosbag::internal {
namespace {

class FileByteSource final : public ByteSource {
 public:
  FileByteSource(int fd, std::uint64_t size, std::filesystem::path path)
      : fd_(fd), size_(size), path_(std::move(path)) {}
  FileByteSource(const FileByteSource&) = delete;
  FileByteSource& operator=(const FileByteSource&) = delete;
  ~FileByteSource() override { ::close(fd_); }

  std::uint64_t size() const override { return size_; }

  Result<std::span<const std::uint8_t>> Read(std::uint64_t offset, std::size_t length,
                                             std::vector<std::uint8_t>& storage) const override {
    storage.resize(length);
    std::size_t done = 0;
    while (done < length) {
      const ssize_t got =
          ::pread(fd_, storage.data() + done, length - done, static_cast<off_t>(offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) return io::OsError(path_, "read", errno);
      if (got == 0) {
        return Error{ErrorCode::kIoError, path_.string() + ": read: the file ends at byte " +
                                              std::to_string(offset + done) +
                                              ", it shrank while it was read"};
      }
      done += static_cast<std::size_t>(got);
    }
    return std::span<const std::uint8_t>(storage);
  }

 private:
  int fd_;
  std::uint64_t size_;
  std::filesystem::path path_;
};

// Bytes in memory, owned (Bag::Parse) or borrowed (one decompressed chunk).
class MemoryByteSource final : public ByteSource {
 public:
  explicit MemoryByteSource(std::vector<std::uint8_t> owned)
      : owned_(std::move(owned)), bytes_(owned_) {}
  explicit MemoryByteSource(std::span<const std::uint8_t> borrowed) : bytes_(borrowed) {}
  MemoryByteSource(const MemoryByteSource&) = delete;
  MemoryByteSource& operator=(const MemoryByteSource&) = delete;

  std::uint64_t size() const override { return bytes_.size(); }

  Result<std::span<const std::uint8_t>> Read(
      std::uint64_t offset, std::size_t length,
      std::vector<std::uint8_t>& /*storage*/) const override {
    assert(offset <= bytes_.size() && length <= bytes_.size() - offset);
    return bytes_.subspan(static_cast<std::size_t>(offset), length);
  }

 private:
  std::vector<std::uint8_t> owned_;
  std::span<const std::uint8_t> bytes_;
};

}  // namespace

Result<std::shared_ptr<const ByteSource>> OpenFileByteSource(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return io::OsError(path, "open", errno);
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    const int error_number = errno;
    ::close(fd);
    return io::OsError(path, "stat", error_number);
  }
  if (!S_ISREG(info.st_mode)) {
    ::close(fd);
    return Error{ErrorCode::kIoError, path.string() + ": not a regular file"};
  }
  return std::shared_ptr<const ByteSource>(
      std::make_shared<FileByteSource>(fd, static_cast<std::uint64_t>(info.st_size), path));
}

std::shared_ptr<const ByteSource> MakeMemoryByteSource(std::vector<std::uint8_t> bytes) {
  return std::make_shared<MemoryByteSource>(std::move(bytes));
}

std::unique_ptr<const ByteSource> MakeViewByteSource(std::span<const std::uint8_t> bytes) {
  return std::make_unique<MemoryByteSource>(bytes);
}

}  // namespace radcal::rosbag::internal

#include "radcal/io/atomic_file_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <random>
#include <string>
#include <system_error>
#include <utility>

#include "radcal/io/atomic_file.hpp"
#include "temporary_files.hpp"

namespace radcal::io {

Result<AtomicFileWriter> AtomicFileWriter::Create(const std::filesystem::path& path) {
  if (path.filename().empty()) {
    return Error{ErrorCode::kInvalidArgument, path.string() + ": not a file name"};
  }
  constexpr int kMaxAttempts = 16;
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    std::filesystem::path temporary_path = internal::TemporaryNameFor(path);
    // 0666 filtered by the umask: the permissions any new file would get.
    const int fd = ::open(temporary_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return AtomicFileWriter(fd, path, std::move(temporary_path));
    if (errno != EEXIST) return OsError(path, "create temporary file", errno);
  }
  return OsError(path, "create temporary file", EEXIST);
}

AtomicFileWriter::AtomicFileWriter(int fd, std::filesystem::path path,
                                   std::filesystem::path temporary_path)
    : fd_(fd), path_(std::move(path)), temporary_path_(std::move(temporary_path)) {}

AtomicFileWriter::AtomicFileWriter(AtomicFileWriter&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      temporary_path_(std::exchange(other.temporary_path_, {})),
      size_(other.size_),
      failed_(other.failed_) {}

AtomicFileWriter& AtomicFileWriter::operator=(AtomicFileWriter&& other) noexcept {
  if (this != &other) {
    Discard();
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    temporary_path_ = std::exchange(other.temporary_path_, {});
    size_ = other.size_;
    failed_ = other.failed_;
  }
  return *this;
}

AtomicFileWriter::~AtomicFileWriter() {
  Discard();
}

void AtomicFileWriter::Discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temporary_path_.empty()) ::unlink(temporary_path_.c_str());
  temporary_path_.clear();
}

Status AtomicFileWriter::Usable() const {
  if (fd_ < 0 || failed_) {
    return Error{ErrorCode::kFailedPrecondition,
                 path_.string() + ": the file was already committed or a write to it failed"};
  }
  return Status::Ok();
}

Status AtomicFileWriter::Append(std::string_view bytes) {
  if (Status usable = Usable(); !usable.ok()) return usable;
  const char* data = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t written = ::write(fd_, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      failed_ = true;
      return OsError(path_, "write", errno);
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  size_ += bytes.size();
  return Status::Ok();
}

Status AtomicFileWriter::Append(std::span<const std::uint8_t> bytes) {
  // Bytes and chars have the same object representation; write(2) takes either.
  return Append(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Status AtomicFileWriter::Commit() {
  if (Status usable = Usable(); !usable.ok()) return usable;
  auto fail = [this](std::string_view step, int error_number) {
    failed_ = true;
    Discard();
    return OsError(path_, step, error_number);
  };
  if (::fsync(fd_) != 0) return fail("fsync", errno);
  // close() may be the first to report a write error (NFS).
  const int closed = ::close(fd_);
  fd_ = -1;
  if (closed != 0) return fail("close", errno);
  if (::rename(temporary_path_.c_str(), path_.c_str()) != 0) {
    return fail("rename temporary file over it", errno);
  }
  temporary_path_.clear();
  // Makes the rename durable: the directory entry lives in the folder, not in the file.
  return SyncFolder(internal::FolderOf(path_));
}

}  // namespace radcal::io

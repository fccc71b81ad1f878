#include "radcal/can/candump_log_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace radcal::can {

Result<std::unique_ptr<CandumpLogWriter>> CandumpLogWriter::Create(
    const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int error = errno;
    const std::string reason = std::strerror(error);
    if (error == EEXIST) {
      return Error{ErrorCode::kInvalidArgument,
                   path.string() + " exists already; a recording never overwrites a log"};
    }
    if (error == ENOENT) {
      return Error{ErrorCode::kNotFound, "cannot create " + path.string() + ": " + reason};
    }
    return Error{ErrorCode::kIoError, "cannot create " + path.string() + ": " + reason};
  }
  return std::unique_ptr<CandumpLogWriter>(new CandumpLogWriter(fd, path));
}

CandumpLogWriter::~CandumpLogWriter() {
  if (fd_ >= 0) ::close(fd_);
}

Status CandumpLogWriter::Append(const io::CandumpRecord& record) {
  if (fd_ < 0) {
    return Error{ErrorCode::kFailedPrecondition, path_.string() + " is closed"};
  }
  Result<std::string> line = io::FormatCandumpLine(record);
  if (!line.ok()) return line.error();
  line->push_back('\n');
  const char* data = line->data();
  std::size_t left = line->size();
  while (left > 0) {
    const ssize_t written = ::write(fd_, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      return Error{ErrorCode::kIoError, "write to " + path_.string() + " failed after " +
                                            std::to_string(lines_) +
                                            " lines: " + std::strerror(errno)};
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  ++lines_;
  return Status::Ok();
}

Status CandumpLogWriter::Close() {
  if (fd_ < 0) return Status::Ok();
  const int fd = std::exchange(fd_, -1);
  const bool synced = ::fsync(fd) == 0;
  const int sync_error = errno;
  const bool closed = ::close(fd) == 0;
  if (!synced) {
    return Error{ErrorCode::kIoError,
                 "fsync of " + path_.string() + " failed: " + std::strerror(sync_error)};
  }
  if (!closed) {
    return Error{ErrorCode::kIoError,
                 "close of " + path_.string() + " failed: " + std::strerror(errno)};
  }
  return Status::Ok();
}

}  // namespace radcal::can

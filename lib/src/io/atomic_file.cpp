#include "radcal/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <random>
#include <string>
#include <system_error>

#include "temporary_files.hpp"

namespace radcal::io {

namespace {

std::string ErrnoText(int error_number) {
  return std::generic_category().message(error_number);
}

/// Closes the descriptor and removes the temporary file unless Release() was called.
class TemporaryFile {
 public:
  TemporaryFile(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }

  int fd() const { return fd_; }
  const std::filesystem::path& path() const { return path_; }

  /// Closes the descriptor, reporting the error that close() may be the first to see (NFS).
  int Close() {
    const int result = ::close(fd_);
    fd_ = -1;
    return result;
  }
  void ForgetPath() { path_.clear(); }

 private:
  int fd_;
  std::filesystem::path path_;
};

/// ".<file>.tmp.": how every temporary name for `path` begins.
std::string TemporaryPrefixFor(const std::filesystem::path& path) {
  // Built by appending: GCC 12 reports a false -Wrestrict on `"." + std::string`.
  std::string prefix = ".";
  prefix += path.filename().string();
  prefix += ".tmp.";
  return prefix;
}

Status WriteAll(int fd, const char* data, std::size_t size, const std::filesystem::path& path) {
  while (size > 0) {
    const ssize_t written = ::write(fd, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      return OsError(path, "write", errno);
    }
    data += written;
    size -= static_cast<std::size_t>(written);
  }
  return Status::Ok();
}

Status WriteBytes(const std::filesystem::path& path, const char* data, std::size_t size) {
  if (path.filename().empty()) {
    return Error{ErrorCode::kInvalidArgument, path.string() + ": not a file name"};
  }
  const std::filesystem::path folder = internal::FolderOf(path);

  constexpr int kMaxAttempts = 16;
  int fd = -1;
  std::filesystem::path temporary_path;
  for (int attempt = 0; attempt < kMaxAttempts && fd < 0; ++attempt) {
    temporary_path = internal::TemporaryNameFor(path);
    // 0666 filtered by the umask: the permissions any new file would get.
    fd = ::open(temporary_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) return OsError(path, "create temporary file", errno);
  }
  if (fd < 0) return OsError(path, "create temporary file", EEXIST);
  TemporaryFile temporary(fd, temporary_path);

  if (Status status = WriteAll(temporary.fd(), data, size, path); !status.ok()) return status;
  if (::fsync(temporary.fd()) != 0) return OsError(path, "fsync", errno);
  if (temporary.Close() != 0) return OsError(path, "close", errno);
  if (::rename(temporary.path().c_str(), path.c_str()) != 0) {
    return OsError(path, "rename temporary file over it", errno);
  }
  temporary.ForgetPath();
  return SyncFolder(folder);
}

/// Whether `name` is a temporary name for a file (after `prefix`: "<pid>.<counter>.<random>") of
/// a process that no longer exists.
bool IsStaleTemporaryName(std::string_view name, std::string_view prefix) {
  if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix) return false;
  name.remove_prefix(prefix.size());
  const std::string_view digits = name.substr(0, name.find('.'));
  const bool is_number =
      !digits.empty() && digits.size() <= 9 &&
      std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!is_number || digits.size() == name.size()) return false;
  const auto pid = static_cast<pid_t>(std::stol(std::string(digits)));
  return pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH;
}

}  // namespace

Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents) {
  return WriteBytes(path, contents.data(), contents.size());
}

Status WriteFileAtomically(const std::filesystem::path& path,
                           std::span<const std::uint8_t> contents) {
  // Bytes and chars have the same object representation; write(2) takes either.
  return WriteBytes(path, reinterpret_cast<const char*>(contents.data()), contents.size());
}

Result<std::size_t> RemoveStaleTemporaryFiles(const std::filesystem::path& path) {
  if (path.filename().empty()) {
    return Error{ErrorCode::kInvalidArgument, path.string() + ": not a file name"};
  }
  const std::filesystem::path folder = internal::FolderOf(path);
  const std::string prefix = TemporaryPrefixFor(path);
  std::size_t removed = 0;
  std::error_code error;
  for (std::filesystem::directory_iterator it(folder, error), end; !error && it != end;
       it.increment(error)) {
    if (!IsStaleTemporaryName(it->path().filename().string(), prefix)) continue;
    if (::unlink(it->path().c_str()) != 0) {
      if (errno == ENOENT) continue;  // removed by someone else meanwhile
      return OsError(it->path(), "remove stale temporary file", errno);
    }
    ++removed;
  }
  if (error) return OsError(folder, "list folder", error.value());
  return removed;
}

Status SyncFolder(const std::filesystem::path& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return OsError(folder, "open folder for fsync", errno);
  const int result = ::fsync(fd);
  const int sync_errno = errno;
  ::close(fd);
  if (result != 0 && sync_errno != EINVAL && sync_errno != EROFS) {
    return OsError(folder, "fsync folder", sync_errno);
  }
  return Status::Ok();
}

Error OsError(const std::filesystem::path& path, std::string_view step, int error_number) {
  const ErrorCode code = error_number == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIoError;
  return Error{code, path.string() + ": " + std::string(step) + ": " + ErrnoText(error_number)};
}

namespace internal {

std::filesystem::path TemporaryNameFor(const std::filesystem::path& path) {
  static std::atomic<std::uint64_t> counter{0};
  thread_local std::mt19937_64 random_bits{std::random_device{}()};
  std::string name = TemporaryPrefixFor(path);
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(counter.fetch_add(1));
  name += '.';
  name += std::to_string(random_bits() % 1'000'000);
  std::filesystem::path temporary = path;
  temporary.replace_filename(name);
  return temporary;
}

std::filesystem::path FolderOf(const std::filesystem::path& path) {
  return path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
}

}  // namespace internal

}  // namespace radcal::io

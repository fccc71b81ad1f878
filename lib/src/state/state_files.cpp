#include "state_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <vector>

namespace radcal::state::internal {

Status EnsureFolder(const std::filesystem::path& folder, unsigned mode) {
  // The missing folders, deepest first.
  std::vector<std::filesystem::path> missing;
  std::filesystem::path existing = folder;
  while (true) {
    struct stat info {};
    if (::stat(existing.c_str(), &info) == 0) {
      if (!S_ISDIR(info.st_mode)) {
        return Error{ErrorCode::kFailedPrecondition,
                     existing.string() + ": exists and is no folder"};
      }
      break;
    }
    if (errno == ENOTDIR) {
      return Error{ErrorCode::kFailedPrecondition,
                   existing.string() + ": a parent of it exists and is no folder"};
    }
    if (errno != ENOENT) return OsError(existing, "stat", errno);
    missing.push_back(existing);
    if (!existing.has_parent_path() || existing.parent_path() == existing) break;
    existing = existing.parent_path();
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    const std::filesystem::path& path = *it;
    if (::mkdir(path.c_str(), static_cast<mode_t>(mode)) != 0) {
      // Another process may have created it since the stat.
      if (errno != EEXIST) return OsError(path, "create folder", errno);
      struct stat info {};
      if (::stat(path.c_str(), &info) != 0 || !S_ISDIR(info.st_mode)) {
        return Error{ErrorCode::kFailedPrecondition, path.string() + ": exists and is no folder"};
      }
      continue;
    }
    if (::chmod(path.c_str(), static_cast<mode_t>(mode)) != 0) {
      return OsError(path, "chmod folder", errno);
    }
    const std::filesystem::path parent =
        path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    if (Status synced = SyncFolder(parent); !synced.ok()) return synced;
  }
  return Status::Ok();
}

Result<std::optional<std::string>> ReadFileIfExists(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return std::optional<std::string>();
    return OsError(path, "open", errno);
  }
  std::string contents;
  char buffer[65536];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int read_errno = errno;
      ::close(fd);
      return OsError(path, "read", read_errno);
    }
    if (n == 0) break;
    contents.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return std::optional<std::string>(std::move(contents));
}

}  // namespace radcal::state::internal

// AtomicFileWriter: a file written piece by piece that appears under its name only when complete.
//
// WriteFileAtomically (atomic_file.hpp) takes the whole contents at once, which is right for a
// result file and wrong for an hour of simulated radar data: that should be written while it is
// generated and never sit in memory. This writer gives the same guarantee for contents that come
// in pieces. It appends to a new temporary file in the destination folder (same folder, so the
// same file system, so rename(2) is atomic); Commit() fsyncs it, renames it over the destination
// and fsyncs the folder. Until Commit() succeeds the destination is untouched: a reader sees the
// old file or the complete new one, never a part. A writer destroyed without a successful Commit()
// (an error on the way, an exception) removes its temporary file.
//
// The temporary file is named like WriteFileAtomically's (".<name>.tmp.<pid>.<n>.<random>"), so a
// stale one left by a crash is recognisable, and created with O_EXCL, so no two writers share one.
// The new file gets the permissions 0666 filtered by the umask, as a new file does.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "radcal/core/result.hpp"

namespace radcal::io {

class AtomicFileWriter {
 public:
  /// Creates the temporary file for `path`. Errors: kInvalidArgument if `path` names no file,
  /// kNotFound if its folder does not exist, kIoError otherwise; the message names the path.
  static Result<AtomicFileWriter> Create(const std::filesystem::path& path);

  AtomicFileWriter(AtomicFileWriter&& other) noexcept;
  AtomicFileWriter& operator=(AtomicFileWriter&& other) noexcept;
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  /// Closes and removes the temporary file unless Commit() succeeded.
  ~AtomicFileWriter();

  /// Appends bytes to the temporary file. kIoError names the path; after a failed Append or after
  /// Commit() every call fails with kFailedPrecondition.
  Status Append(std::string_view bytes);
  Status Append(std::span<const std::uint8_t> bytes);

  /// fsync, close, rename over the destination, fsync the folder. Errors as Append; on failure the
  /// temporary file is removed and the destination left as it was.
  Status Commit();

  /// The destination.
  const std::filesystem::path& path() const { return path_; }
  /// Bytes appended so far.
  std::uint64_t size() const { return size_; }

 private:
  AtomicFileWriter(int fd, std::filesystem::path path, std::filesystem::path temporary_path);
  Status Usable() const;
  void Discard();

  int fd_ = -1;
  std::filesystem::path path_;
  std::filesystem::path temporary_path_;
  std::uint64_t size_ = 0;
  bool failed_ = false;
};

}  // namespace radcal::io

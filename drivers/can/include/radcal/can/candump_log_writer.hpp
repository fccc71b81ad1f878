// CandumpLogWriter: a candump log written line by line while frames arrive.
//
// A recording is a log, not a state file: it grows for as long as the drive lasts, and what has
// been written must survive an abrupt stop (a killed process, a pulled key). So unlike radcal's
// result files (written atomically, see radcal/io/atomic_file.hpp) each line goes to the kernel
// with its own write(2) as soon as it is formatted: a killed process loses at most the line being
// written; Close() adds an fsync so the log also survives a power cut after a clean stop. The file
// must not exist yet: a recording never overwrites an earlier drive. Lines are formatted by
// io::FormatCandumpLine, the same writer as io::WriteCandumpLog, so io::ReadCandumpLog reads them
// back exactly.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include "radcal/core/result.hpp"
#include "radcal/io/candump.hpp"

namespace radcal::can {

class CandumpLogWriter {
 public:
  /// Creates `path` (0666 & ~umask). Errors: kInvalidArgument if it exists already, kNotFound if
  /// its folder does not, kIoError otherwise; the message names the path.
  static Result<std::unique_ptr<CandumpLogWriter>> Create(const std::filesystem::path& path);

  ~CandumpLogWriter();
  CandumpLogWriter(const CandumpLogWriter&) = delete;
  CandumpLogWriter& operator=(const CandumpLogWriter&) = delete;

  /// Formats and writes one line. Errors: kInvalidArgument for a record FormatCandumpLine
  /// rejects (nothing written), kIoError for a failed write (the log ends there).
  Status Append(const io::CandumpRecord& record);

  /// fsyncs and closes; later Appends fail with kFailedPrecondition.
  Status Close();

  std::uint64_t lines() const { return lines_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  CandumpLogWriter(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}

  int fd_;
  std::filesystem::path path_;
  std::uint64_t lines_ = 0;
};

}  // namespace radcal::can

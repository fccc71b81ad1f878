// Atomic file replacement: every file radcal writes appears either complete or not at all.
//
// A calibration daemon can be killed or lose power at any moment. If it overwrote a result file in
// place, a crash in the middle would leave a truncated file that a later run might read as valid.
// WriteFileAtomically therefore writes the contents to a new temporary file in the destination
// folder (same folder, so the same file system, so rename(2) is atomic), flushes and fsyncs it,
// renames it over the destination and finally fsyncs the folder so that the rename itself is
// durable. A reader sees the old file or the new one, never a mix. On any failure the temporary
// file is removed and the destination is left untouched.
//
// A process killed in the middle of a write leaves its temporary file behind (the destination is
// untouched); RemoveStaleTemporaryFiles deletes those of processes that no longer exist.
//
// The new file gets the permissions 0666 filtered by the process umask, like any newly created
// file; it does not inherit the permissions of the file it replaces. If the destination is a
// symbolic link, the link itself is replaced by a regular file (rename semantics).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "radcal/core/result.hpp"

namespace radcal::io {

/// Replaces (or creates) `path` with `contents`, atomically and durably (see above).
/// Errors: kNotFound if the folder does not exist, kIoError for any other operating system failure;
/// the message names the path and the failing step.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

/// The same for binary contents.
Status WriteFileAtomically(const std::filesystem::path& path,
                           std::span<const std::uint8_t> contents);

/// Removes the temporary files that WriteFileAtomically left beside `path` when its process died
/// in the middle of a write: those named for `path` whose writing process no longer exists (the
/// temporary name carries the writer's process id). Returns how many it removed.
/// Errors: kNotFound if the folder does not exist, kIoError when it cannot be listed or a stale
/// file cannot be removed.
Result<std::size_t> RemoveStaleTemporaryFiles(const std::filesystem::path& path);

/// fsync of a folder, so that the names created, renamed or removed in it are durable (the
/// directory entry lives in the folder, not in the file). File systems that cannot fsync a folder
/// (EINVAL, EROFS) are not an error: the data itself is synced by then.
Status SyncFolder(const std::filesystem::path& folder);

/// "<path>: <step>: <strerror>", kNotFound for ENOENT, else kIoError: the error of one failed
/// operating-system step on a file.
Error OsError(const std::filesystem::path& path, std::string_view step, int error_number);

}  // namespace radcal::io

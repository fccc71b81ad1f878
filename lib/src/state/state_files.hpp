// The operating-system steps of the state store: folders created durably with an exact mode,
// whole files read with errors that name them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "radcal/core/result.hpp"
#include "radcal/io/atomic_file.hpp"

namespace radcal::state::internal {

// The file steps shared with the atomic writer.
using io::OsError;
using io::SyncFolder;

/// Creates `folder` and every missing parent with exactly `mode` (chmod after mkdir, so that the
/// umask does not narrow it), each made durable by an fsync of its parent. An existing folder is
/// left as it is. kFailedPrecondition when the path or a parent exists and is no folder.
Status EnsureFolder(const std::filesystem::path& folder, unsigned mode);

/// The whole file, or nullopt when it does not exist. kIoError when it cannot be read.
Result<std::optional<std::string>> ReadFileIfExists(const std::filesystem::path& path);

}  // namespace radcal::state::internal

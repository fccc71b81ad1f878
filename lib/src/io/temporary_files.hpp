// The temporary files of the atomic writers (WriteFileAtomically, AtomicFileWriter): one naming,
// so that RemoveStaleTemporaryFiles finds what either left behind.
#pragma once

#include <filesystem>

namespace radcal::io::internal {

/// ".<file>.tmp.<pid>.<counter>.<random>" beside `path`: a name no other writer uses at the same
/// time (two threads, two processes, a stale file from a crash).
std::filesystem::path TemporaryNameFor(const std::filesystem::path& path);

/// The folder that holds `path` ("." for a bare file name).
std::filesystem::path FolderOf(const std::filesystem::path& path);

}  // namespace radcal::io::internal

// Recorded inputs as sources: a radar log of any recorded format and a TUM pose file, streamed
// from disk as fast as the consumer takes them (the queue waits for room: nothing is dropped, and
// at most `capacity` items are in memory). In replay the recording's own stamps are the time base.
// A damaged line or frame costs that line or frame: it is counted under the source's errors and
// logged (the first few of each kind), and the replay goes on.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>

#include "radcal/core/result.hpp"
#include "radcal/replay/radar_log.hpp"
#include "radcal/sources/queued_source.hpp"

namespace radcal::sources {

/// Opens (and checks the format of) a radar log and starts replaying it. Errors: the file cannot be
/// read, its format is unknown, the options are invalid.
Result<std::unique_ptr<RadarSource>> OpenRadarLogSource(const std::filesystem::path& path,
                                                        replay::RadarLogOptions options,
                                                        std::size_t capacity = 256);

/// Opens a TUM file (`# segment`, `# covariance` lines included) and starts replaying it.
Result<std::unique_ptr<CameraPoseSource>> OpenTumPoseSource(const std::filesystem::path& path,
                                                            std::size_t capacity = 1024);

}  // namespace radcal::sources

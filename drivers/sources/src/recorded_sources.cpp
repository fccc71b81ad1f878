#include "radcal/sources/recorded_sources.hpp"

#include <spdlog/spdlog.h>

#include <string>
#include <utility>

#include "radcal/io/tum_poses.hpp"

namespace radcal::sources {

namespace {

// The first few problems of a replay are logged in full; after that only counted, so that a
// damaged hour of log cannot flood the journal.
constexpr std::uint64_t kLoggedProblems = 5;

}  // namespace

Result<std::unique_ptr<RadarSource>> OpenRadarLogSource(const std::filesystem::path& path,
                                                        replay::RadarLogOptions options,
                                                        std::size_t capacity) {
  if (std::string why; !options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, path.string() + ": " + why};
  }
  if (options.format == replay::RadarLogFormat::kAuto) {
    Result<replay::RadarLogFormat> format = replay::DetectRadarLogFormat(path);
    if (!format.ok()) return format.error();
    options.format = *format;
  }
  const std::string description =
      "replay " + path.string() + " (" + replay::ToString(options.format) + ")";
  return RadarSource::Start(
      description, capacity, platform::OverflowPolicy::kWaitForRoom,
      [path, options](Emitter<RadarFrame>& emitter) mutable -> std::string {
        options.stop_requested = emitter.stop_flag();
        options.pace = replay::ReplayPace::kAsFastAsPossible;  // the consumer paces
        Result<replay::RadarLogSummary> summary = replay::ReplayRadarLog(
            path, options, [&emitter](RadarFrame&& frame) { emitter.Emit(std::move(frame)); });
        if (!summary.ok()) {
          spdlog::error("radar replay: {}", summary.error().ToString());
          emitter.CountError("read_errors");
          return summary.error().ToString();
        }
        for (const auto& [name, count] : summary->counters) emitter.SetErrorCount(name, count);
        emitter.SetErrorCount("truncated_frames", summary->truncated_frames);
        emitter.SetErrorCount("malformed_frames", summary->malformed_frames);
        emitter.SetErrorCount("bad_records", summary->bad_records);
        if (summary->bad_records > 0) {
          spdlog::warn("radar replay: {} bad records, the first: {}", summary->bad_records,
                       summary->first_bad_record);
        }
        return "end of file";
      });
}

Result<std::unique_ptr<CameraPoseSource>> OpenTumPoseSource(const std::filesystem::path& path,
                                                            std::size_t capacity) {
  Result<io::TumPoseReader> opened = io::TumPoseReader::Open(path);
  if (!opened.ok()) return opened.error();
  auto reader = std::make_shared<io::TumPoseReader>(std::move(*opened));
  return CameraPoseSource::Start(
      "replay " + path.string() + " (tum)", capacity, platform::OverflowPolicy::kWaitForRoom,
      [reader](Emitter<StampedPose>& emitter) -> std::string {
        std::uint64_t bad_lines = 0;
        while (!emitter.stop_requested()) {
          Result<std::optional<StampedPose>> pose = reader->Next();
          if (!pose.ok()) {
            if (pose.error().code == ErrorCode::kIoError) return pose.error().ToString();
            emitter.CountError("bad_lines");
            if (++bad_lines <= kLoggedProblems) {
              spdlog::warn("camera replay: skipped {}", pose.error().message);
            }
            continue;
          }
          if (!*pose) return "end of file";
          if (!emitter.Emit(std::move(**pose))) break;
        }
        return "stopped";
      });
}

}  // namespace radcal::sources

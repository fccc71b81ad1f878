// `radcal decode`: any recorded radar log -> the radar detection CSV, with a summary of what the
// decoder saw (frames, points, damage, TLV types).
#include <cstdio>
#include <string>

#include "command_line.hpp"
#include "commands.hpp"
#include "radar_log_options.hpp"
#include "radcal/io/radar_csv.hpp"
#include "radcal/replay/radar_log.hpp"

namespace radcal::cli {
namespace {

void PrintSummary(const replay::RadarLogSummary& summary, std::size_t frames_written,
                  const std::string& out) {
  std::printf("radcal decode: %s (%s)\n", replay::ToString(summary.format),
              summary.framing.c_str());
  std::printf("frames           %llu (%llu without detections)\n",
              static_cast<unsigned long long>(summary.frames),
              static_cast<unsigned long long>(summary.frames_without_points));
  std::printf("points           %llu\n", static_cast<unsigned long long>(summary.points));
  std::printf("truncated frames %llu (dropped, never written)\n",
              static_cast<unsigned long long>(summary.truncated_frames));
  std::printf("malformed frames %llu\n", static_cast<unsigned long long>(summary.malformed_frames));
  std::printf("frame gaps       %llu (%llu frame numbers missing)\n",
              static_cast<unsigned long long>(summary.frame_number_gaps),
              static_cast<unsigned long long>(summary.missing_frames));
  if (summary.bad_records > 0) {
    std::printf("bad records      %llu\n", static_cast<unsigned long long>(summary.bad_records));
  }
  if (!summary.tlv_types_seen.empty()) {
    std::printf("TLV types        ");
    for (const std::uint32_t type : summary.tlv_types_seen) std::printf("%u ", type);
    std::printf("\n");
  }
  for (const auto& [name, count] : summary.counters) {
    if (count > 0)
      std::printf("  %-22s %llu\n", name.c_str(), static_cast<unsigned long long>(count));
  }
  std::printf("wrote            %s (%zu frames with detections)\n", out.c_str(), frames_written);
}

}  // namespace

int RunDecode(const Arguments& args) {
  std::vector<OptionSpec> specs = {
      {"--input", "FILE", "recorded radar log (required)"},
      {"--out", "CSV", "radar detection CSV to write (required)"},
  };
  AppendRadarLogOptionSpecs("--format", "--topic", &specs);
  CommandLine command_line(
      "decode",
      "Decodes a recorded radar log (TI UART capture, host-timestamped chunks, candump log of\n"
      "the TI CAN-FD scheme, ROS1 bag, or radar CSV) into the radar detection CSV.",
      std::move(specs));
  if (const auto exit_code = command_line.ParseOrExit(args)) return *exit_code;
  const auto input = command_line.String("--input", std::nullopt);
  const auto out = command_line.String("--out", std::nullopt);
  const auto options = ParseRadarLogOptions(command_line, "--format", "--topic");
  if (const Error* error = FirstError(input, out, options)) return UsageFailure(*error);

  auto log = replay::ReadRadarLog(*input, *options);
  if (!log.ok()) {
    std::fprintf(stderr, "radcal decode: %s\n", log.error().ToString().c_str());
    return kExitFailure;
  }
  std::size_t frames_with_points = 0;
  for (const RadarFrame& frame : log->frames) frames_with_points += frame.points.empty() ? 0 : 1;
  if (Status written = io::WriteRadarCsv(*out, log->frames); !written.ok()) {
    std::fprintf(stderr, "radcal decode: %s\n", written.error().ToString().c_str());
    return kExitFailure;
  }
  PrintSummary(log->summary, frames_with_points, *out);
  return kExitOk;
}

}  // namespace radcal::cli

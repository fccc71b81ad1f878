// `radcal record-can`: records a live SocketCAN interface into a candump log, so that a drive can
// be decoded and calibrated later (`radcal decode --format candump`). By default only the TI
// radar scheme's identifiers are captured (of every sensor offset, so several radars on one bus
// are all kept); --all-ids records the whole bus. Ctrl-C (SIGINT) or SIGTERM ends the recording
// cleanly; even an abrupt kill loses at most the line being written.
#include <atomic>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <string>

#include "command_line.hpp"
#include "commands.hpp"
#include "radcal/can/candump_recorder.hpp"
#include "radcal/can/socketcan_transport.hpp"
#include "radcal/can/ti_can_options.hpp"

namespace radcal::cli {
namespace {

std::atomic<bool> g_stop_requested{false};

extern "C" void RequestStop(int /*signal*/) {
  g_stop_requested.store(true);
}

/// A sensor offset as written by users: decimal or 0x-prefixed hex.
std::optional<std::uint32_t> ParseOffset(const std::string& text) {
  std::string_view digits = text;
  int base = 10;
  if (digits.starts_with("0x") || digits.starts_with("0X")) {
    digits.remove_prefix(2);
    base = 16;
  }
  std::uint32_t value = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value, base);
  if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size()) {
    return std::nullopt;
  }
  return value;
}

int Usage(const std::string& message) {
  std::fprintf(stderr, "radcal %s\n", message.c_str());
  return kExitUsage;
}

}  // namespace

int RunRecordCan(const Arguments& args) {
  CommandLine command_line(
      "record-can",
      "Records a SocketCAN interface into a candump log (one line per frame, written as it\n"
      "arrives) until --duration has passed or Ctrl-C.",
      {
          {"--interface", "NAME", "CAN interface, e.g. can0 (required)"},
          {"--out", "FILE", "candump log to create; must not exist (required)"},
          {"--duration", "S", "stop after S seconds (default: until Ctrl-C)"},
          {"--all-ids", "", "record every frame on the bus, not only the TI radar identifiers"},
          {"--sensor-offset", "N",
           "record only the radar with this identifier offset (0x000..0x700; default: all)"},
      });
  if (const auto exit_code = command_line.ParseOrExit(args)) return *exit_code;
  const auto interface = command_line.String("--interface", std::nullopt);
  if (!interface.ok()) return Usage(interface.error().message);
  const auto out = command_line.String("--out", std::nullopt);
  if (!out.ok()) return Usage(out.error().message);

  can::CandumpRecorderOptions recorder_options;
  if (command_line.Has("--duration")) {
    const auto seconds = command_line.Double("--duration", std::nullopt, 1e-3, 1e7);
    if (!seconds.ok()) return Usage(seconds.error().message);
    recorder_options.duration = DurationFromSeconds(*seconds);
  }

  can::SocketCanOptions socket_options;
  socket_options.interface = *interface;
  if (command_line.Has("--all-ids") && command_line.Has("--sensor-offset")) {
    return Usage("record-can: --all-ids and --sensor-offset exclude each other");
  }
  if (!command_line.Has("--all-ids")) {
    can::TiCanOptions scheme;
    if (const auto text = command_line.Value("--sensor-offset")) {
      const std::optional<std::uint32_t> offset = ParseOffset(*text);
      scheme.sensor_offset = offset.value_or(0xFFFFFFFF);
      if (std::string why; !offset || !scheme.IsValid(&why)) {
        return Usage(
            "record-can: option --sensor-offset expects 0x000..0x700 in steps of "
            "0x100, got '" +
            *text + "'");
      }
    }
    socket_options.filters = scheme.Filters(/*all_sensors=*/!command_line.Has("--sensor-offset"));
  }
  if (std::string why; !socket_options.IsValid(&why)) return Usage("record-can: " + why);

  Result<std::unique_ptr<can::SocketCanTransport>> transport =
      can::SocketCanTransport::Open(socket_options);
  if (!transport.ok()) {
    std::fprintf(stderr, "radcal record-can: %s\n", transport.error().message.c_str());
    return kExitFailure;
  }

  g_stop_requested.store(false);
  struct sigaction action {};
  action.sa_handler = RequestStop;
  sigemptyset(&action.sa_mask);
  struct sigaction previous_int {};
  struct sigaction previous_term {};
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
  std::fprintf(stderr, "radcal record-can: recording %s into %s (Ctrl-C to stop)\n",
               interface->c_str(), out->c_str());
  const Result<can::CandumpRecording> recording =
      can::RecordCandump(**transport, *out, recorder_options, &g_stop_requested);
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);

  if (!recording.ok()) {
    std::fprintf(stderr, "radcal record-can: %s\n", recording.error().message.c_str());
    return kExitFailure;
  }
  std::printf("radcal record-can: %llu frames in %.1f s written to %s (%s)\n",
              static_cast<unsigned long long>(recording->frames_written),
              ToSeconds(recording->elapsed), out->c_str(), can::ToString(recording->end));
  if ((*transport)->invalid_frames() > 0 || recording->unwritable_frames > 0) {
    std::printf("radcal record-can: skipped %llu invalid frames\n",
                static_cast<unsigned long long>((*transport)->invalid_frames() +
                                                recording->unwritable_frames));
  }
  return kExitOk;
}

}  // namespace radcal::cli

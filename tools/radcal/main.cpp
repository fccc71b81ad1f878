// radcal: the offline tool. `radcal <command> [options]`; `radcal <command> --help` for details.
#include <array>
#include <cstdio>
#include <string_view>

#include "commands.hpp"

namespace {

struct CommandEntry {
  std::string_view name;
  std::string_view summary;
  int (*run)(const radcal::cli::Arguments&);
};

constexpr std::array kCommands = {
    CommandEntry{"simulate", "write a simulated radar/camera scenario with its ground truth",
                 radcal::cli::RunSimulate},
    CommandEntry{"decode", "decode a recorded radar log into the radar detection CSV",
                 radcal::cli::RunDecode},
    CommandEntry{"ego-velocity", "estimate the radar ego-velocity of every frame of a radar log",
                 radcal::cli::RunEgoVelocity},
    CommandEntry{
        "camera-poses",
        "compute camera poses (visual odometry, chessboard, AprilTag) from recorded frames",
        radcal::cli::RunCameraPoses},
    CommandEntry{"calibrate",
                 "estimate the radar-to-camera extrinsic, time offset and scale from recorded data",
                 radcal::cli::RunCalibrate},
    CommandEntry{"timeline",
                 "print the history of a radcald state directory, optionally against a reference",
                 radcal::cli::RunTimeline},
    CommandEntry{"record-can",
                 "record CAN / CAN-FD traffic of a SocketCAN interface as a candump log",
                 radcal::cli::RunRecordCan},
    CommandEntry{"status", "print the state of a running radcald, per radar, in words",
                 radcal::cli::RunStatus},
    CommandEntry{"recalibrate", "ask radcald to solve the current window now",
                 radcal::cli::RunRecalibrate},
    CommandEntry{"approve", "adopt the calibration radcald holds for approval after a drift",
                 radcal::cli::RunApprove},
    CommandEntry{"reject", "discard the calibration radcald holds for approval",
                 radcal::cli::RunReject},
    CommandEntry{"rollback", "return radcald to the N-th previous active calibration",
                 radcal::cli::RunRollback},
    CommandEntry{"pause", "stop radcald's automatic recalibration", radcal::cli::RunPause},
    CommandEntry{"resume", "resume radcald's automatic recalibration", radcal::cli::RunResume},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out, "usage: radcal <command> [options]\n\ncommands:\n");
  for (const CommandEntry& command : kCommands) {
    std::fprintf(out, "  %-12.*s %.*s\n", static_cast<int>(command.name.size()),
                 command.name.data(), static_cast<int>(command.summary.size()),
                 command.summary.data());
  }
  std::fprintf(out, "\n'radcal <command> --help' describes a command's options.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return radcal::cli::kExitUsage;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return radcal::cli::kExitOk;
  }
  for (const CommandEntry& command : kCommands) {
    if (command.name == name) return command.run(radcal::cli::Arguments(argv + 2, argv + argc));
  }
  std::fprintf(stderr, "radcal: unknown command '%s'\n\n", argv[1]);
  PrintUsage(stderr);
  return radcal::cli::kExitUsage;
}

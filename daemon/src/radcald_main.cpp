// radcald: the on-vehicle radar-to-camera calibration service (docs/radcald.md).
//
//   radcald [--config FILE]                       run as configured (live sources)
//   radcald --check-config FILE                   report every problem of FILE, exit 0 / 1
//   radcald --replay-radar FILE [--replay-radar FILE ...] [--replay-radar-format FMT]
//           --replay-camera-poses FILE [--speed max|FACTOR] [--state-dir DIR] [--config FILE]
//                                                 the same pipeline on recordings, then exit
// Exit codes: 0 done (a replay ran to its end, or a signal stopped the service), 1 the service
// could not start or a source failed, 2 the command line is wrong.
#include <signal.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "command_line.hpp"
#include "radcal/daemon/config_loader.hpp"
#include "radcal/daemon/daemon.hpp"
#include "radcal/daemon/logging.hpp"
#include "radcal/daemon/runtime_options.hpp"
#include "radcal/state/state_store.hpp"
#include "radcal/state/timeline.hpp"

namespace {

using radcal::daemon::DaemonConfig;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

radcal::cli::CommandLine MakeCommandLine() {
  return radcal::cli::CommandLine(
      "radcald",
      "keeps the radar-to-camera calibration true (a service; or a replay of recordings)",
      {
          {"--config", "FILE", "the YAML configuration (default: every key at its default)"},
          {"--check-config", "FILE", "report every problem of FILE and exit (0: valid)"},
          {"--replay-radar", "FILES",
           "replay these radar recordings, one per configured radar, comma separated"},
          {"--replay-radar-format", "FMT", "auto, csv, ti-uart, ti-chunks, candump, rosbag"},
          {"--replay-camera-poses", "FILE", "replay the camera poses of this TUM file"},
          {"--replay-images", "DIR",
           "or replay the frames of this EuRoC folder (DIR/data.csv, DIR/data/) through the "
           "configured camera.mode (VO by default)"},
          {"--intrinsics", "FILE", "the camera intrinsics for --replay-images"},
          {"--speed", "max|FACTOR",
           "replay as fast as possible (max, deterministic) or FACTOR x the recorded pace "
           "(default max)"},
          {"--state-dir", "DIR", "the state directory (default: the configuration's)"},
          {"--quiet", "", "no timeline at the end of a replay"},
          {"--version", "", "print the version and exit"},
      },
      /*program=*/"");
}

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return parts;
}

// SIGTERM and SIGINT end the service, SIGHUP asks for a reload; they are taken by sigwait on a
// thread of their own (blocked everywhere else), so that stopping runs ordinary code, not a signal
// handler.
class SignalThread {
 public:
  /// `on_hangup` decides on a reload: it returns true when the daemon is to stop for one.
  SignalThread(radcal::daemon::Daemon* daemon, std::function<bool()> on_hangup)
      : daemon_(daemon), on_hangup_(std::move(on_hangup)) {
    thread_ = std::thread([this] { Run(); });
  }
  ~SignalThread() {
    done_ = true;
    ::pthread_kill(thread_.native_handle(), SIGUSR1);
    thread_.join();
  }

  static void BlockInThisThread() {
    sigset_t set = Set();
    ::pthread_sigmask(SIG_BLOCK, &set, nullptr);
  }

 private:
  static sigset_t Set() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    sigaddset(&set, SIGUSR1);  // wakes the thread at exit
    return set;
  }

  void Run() {
    const sigset_t set = Set();
    while (!done_) {
      int signal = 0;
      if (::sigwait(&set, &signal) != 0) continue;
      if (signal == SIGTERM || signal == SIGINT) {
        spdlog::info("{}: stopping", signal == SIGTERM ? "SIGTERM" : "SIGINT");
        daemon_->Stop();
      } else if (signal == SIGHUP) {
        if (on_hangup_()) daemon_->Stop(radcal::daemon::Daemon::StopReason::kReload);
      }
    }
  }

  radcal::daemon::Daemon* daemon_;
  std::function<bool()> on_hangup_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

int main(int argc, char** argv) {
  SignalThread::BlockInThisThread();  // before any thread starts, so that every thread inherits it
  radcal::cli::CommandLine command_line = MakeCommandLine();
  const std::vector<std::string_view> args(argv + 1, argv + argc);
  if (std::optional<int> exit = command_line.ParseOrExit(args)) return *exit;
  if (command_line.Has("--version")) {
    std::printf("radcald %s\n", RADCAL_VERSION);
    return kExitOk;
  }
  if (std::optional<std::string> file = command_line.Value("--check-config")) {
    return radcal::daemon::CheckConfig(*file, std::cout);
  }

  DaemonConfig config;
  if (std::optional<std::string> file = command_line.Value("--config")) {
    radcal::Result<DaemonConfig> loaded = radcal::daemon::LoadDaemonConfig(*file);
    if (!loaded.ok()) {
      std::fprintf(stderr, "radcald: %s\n", loaded.error().message.c_str());
      return kExitFailure;
    }
    config = std::move(*loaded);
  }
  radcal::daemon::SetUpLogging(config.daemon.log_level);
  spdlog::info("radcald {} starting", RADCAL_VERSION);
  spdlog::debug("configuration:\n{}", radcal::daemon::Describe(config));
  if (std::optional<std::string> dir = command_line.Value("--state-dir")) {
    config.daemon.state_dir = *dir;
  }

  std::optional<radcal::daemon::ReplayInputs> replay;
  const bool replaying = command_line.Has("--replay-radar") ||
                         command_line.Has("--replay-camera-poses") ||
                         command_line.Has("--replay-images");
  if (replaying) {
    const bool poses = command_line.Has("--replay-camera-poses");
    const bool images = command_line.Has("--replay-images");
    if (!command_line.Has("--replay-radar") || poses == images) {
      std::fprintf(stderr,
                   "radcald: a replay needs --replay-radar and one of --replay-camera-poses and "
                   "--replay-images\n");
      return kExitUsage;
    }
    if (images != command_line.Has("--intrinsics")) {
      std::fprintf(stderr, "radcald: --replay-images and --intrinsics go together\n");
      return kExitUsage;
    }
    radcal::daemon::ReplayInputs inputs;
    for (const std::string& file : SplitCommas(*command_line.Value("--replay-radar"))) {
      inputs.radar_files.emplace_back(file);
    }
    if (poses) {
      inputs.camera_poses = *command_line.Value("--replay-camera-poses");
    } else {
      inputs.camera_images = *command_line.Value("--replay-images");
      inputs.camera_intrinsics = *command_line.Value("--intrinsics");
    }
    if (std::optional<std::string> format = command_line.Value("--replay-radar-format")) {
      std::optional<radcal::daemon::ReplayFormat> parsed =
          radcal::daemon::ReplayFormatFromName(*format);
      if (!parsed) {
        std::fprintf(stderr, "radcald: --replay-radar-format: unknown format '%s'\n",
                     format->c_str());
        return kExitUsage;
      }
      inputs.radar_format = *parsed;
    }
    const std::string speed = command_line.Value("--speed").value_or("max");
    if (speed != "max") {
      radcal::Result<double> factor = command_line.Double("--speed", std::nullopt, 1e-3, 1e6);
      if (!factor.ok()) {
        std::fprintf(stderr, "radcald: %s\n", factor.error().message.c_str());
        return kExitUsage;
      }
      inputs.speed = *factor;
    }
    replay = std::move(inputs);
  } else if (command_line.Has("--speed") || command_line.Has("--replay-radar-format")) {
    std::fprintf(stderr, "radcald: --speed and --replay-radar-format belong to a replay\n");
    return kExitUsage;
  }

  const std::optional<std::string> config_file = command_line.Value("--config");
  const std::optional<std::string> state_dir = command_line.Value("--state-dir");
  // SIGHUP: the configuration file is read again and checked whole; an invalid one is refused
  // (every problem logged) and the running service goes on untouched. A valid, changed one
  // replaces the running daemon: it stops, keeping its state directory, and a daemon of the new
  // configuration resumes from that state (the sliding window starts empty).
  std::mutex reload_mutex;
  std::optional<DaemonConfig> reloaded;
  radcal::Result<std::unique_ptr<radcal::daemon::Daemon>> daemon =
      radcal::daemon::Daemon::Create(config, replay);
  if (!daemon.ok()) {
    std::fprintf(stderr, "radcald: %s\n", daemon.error().message.c_str());
    return kExitFailure;
  }
  while (true) {
    const auto on_hangup = [&]() -> bool {
      if (replaying) {
        spdlog::warn("SIGHUP: a replay runs with its configuration to the end; ignored");
        return false;
      }
      if (!config_file) {
        spdlog::warn("SIGHUP: started without --config, there is no file to reload; ignored");
        return false;
      }
      radcal::Result<DaemonConfig> loaded = radcal::daemon::LoadDaemonConfig(*config_file);
      if (loaded.ok() && state_dir) loaded->daemon.state_dir = *state_dir;
      radcal::Status checked =
          loaded.ok() ? radcal::daemon::Daemon::Check(*loaded) : radcal::Status(loaded.error());
      if (!checked.ok()) {
        spdlog::error("SIGHUP: {} refused, the running configuration is kept: {}", *config_file,
                      checked.error().message);
        return false;
      }
      if (*loaded == config) {
        spdlog::info("SIGHUP: {} is unchanged; nothing to reload", *config_file);
        return false;
      }
      spdlog::info("SIGHUP: reloading {}", *config_file);
      const std::lock_guard lock(reload_mutex);
      reloaded = std::move(*loaded);
      return true;
    };
    radcal::Status ran;
    {
      SignalThread signals(daemon->get(), on_hangup);
      ran = (*daemon)->Run();
    }
    if (!ran.ok()) {
      std::fprintf(stderr, "radcald: %s\n", ran.error().message.c_str());
      return kExitFailure;
    }
    std::optional<DaemonConfig> next;
    {
      const std::lock_guard lock(reload_mutex);
      next = std::move(reloaded);
      reloaded.reset();
    }
    if (!next) break;
    daemon->reset();  // its sources and state files are closed before the next one opens them
    radcal::daemon::SetUpLogging(next->daemon.log_level);
    radcal::Result<std::unique_ptr<radcal::daemon::Daemon>> replacement =
        radcal::daemon::Daemon::Create(*next, std::nullopt);
    if (!replacement.ok()) {
      // Checked before the old daemon stopped; what fails now is the state directory.
      spdlog::error("reload: {}; going on with the previous configuration",
                    replacement.error().message);
      replacement = radcal::daemon::Daemon::Create(config, std::nullopt);
      if (!replacement.ok()) {
        std::fprintf(stderr, "radcald: %s\n", replacement.error().message.c_str());
        return kExitFailure;
      }
    } else {
      config = std::move(*next);
      spdlog::info("reload: running the new configuration");
    }
    daemon = std::move(replacement);
  }
  if (replaying && !command_line.Has("--quiet")) {
    radcal::Result<radcal::state::StateStore> store =
        radcal::state::StateStore::Open((*daemon)->state_dir());
    if (store.ok()) {
      if (radcal::Result<radcal::state::StoredState> stored = store->Load(); stored.ok()) {
        std::cout << radcal::state::FormatTimeline(*stored, std::nullopt);
      }
    }
  }
  if ((*daemon)->SolveStillRunning()) {
    // Stopped by a signal during a solve: the state is on disk, the solve's outcome is not wanted,
    // and at its low priority it may take longer to reach its next cancellation check than
    // systemd's stop timeout allows. The process ends without waiting for it.
    spdlog::info("exiting without waiting for the cancelled solve");
    spdlog::shutdown();
    std::cout.flush();
    std::_Exit(kExitOk);
  }
  return kExitOk;
}

// Daemon: radcald's composition of its parts, from a configuration to a running service.
//
// It opens the state directory and resumes every radar's supervisor from it, opens the sources
// the configuration (or the command line, for a replay) names, starts the calibration worker and
// runs the estimator on the calling thread until a signal (SIGTERM, SIGINT) or, in replay, the end
// of the inputs. Every event of every radar is logged, appended to the radar's history and
// followed by its active.json, in that order, before the next measurement is taken.
//
// The control socket (control_server.hpp, control_handler.hpp) listens at
// <runtime_dir>/control.sock while the estimator runs; a replay opens it only when asked
// (ReplayInputs::control_socket), so that replays never collide with a running service.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/daemon/daemon_config.hpp"
#include "radcal/daemon/estimator.hpp"

namespace radcal::daemon {

/// What the command line adds to the configuration for a replay.
struct ReplayInputs {
  /// One recording per radar of the configuration, in order (a default configuration has one).
  std::vector<std::filesystem::path> radar_files;
  std::optional<ReplayFormat> radar_format;
  /// The camera: a TUM pose file, or (when empty) an EuRoC image folder through the configured
  /// camera.mode (VO or a fiducial) with its intrinsics.
  std::filesystem::path camera_poses;
  std::filesystem::path camera_images;
  std::filesystem::path camera_intrinsics;
  /// nullopt: as fast as possible (deterministic).
  std::optional<double> speed;
  /// Serve the control socket in the configuration's runtime_dir during the replay.
  bool control_socket = false;
};

struct DaemonCounters {
  std::uint64_t events = 0;
  std::uint64_t history_write_errors = 0;
  std::uint64_t active_write_errors = 0;
};

/// The state in one line, for systemd's STATUS= ("front: calibrated, 3 of 4 windows accepted,
/// cooldown").
std::string StatusLine(const EstimatorStatus& status);

class Daemon {
 public:
  /// Checks the configuration with the replay applied, opens the state directory and resumes from
  /// it. Errors: an invalid configuration (every problem), an unusable state directory, a stored
  /// state that does not fit the configuration.
  static Result<std::unique_ptr<Daemon>> Create(DaemonConfig config,
                                                std::optional<ReplayInputs> replay);

  ~Daemon();

  /// Opens the sources and runs until Stop() or the end of a replay. Errors: a source that
  /// cannot be opened.
  Status Run();
  /// Every problem of `config` that Create would refuse it for, without opening anything: for a
  /// reload that must be refused whole before the running daemon stops.
  static Status Check(const DaemonConfig& config);

  enum class StopReason { kShutdown, kReload };
  /// Ends Run() soon (any thread; not from a signal handler: use a signal thread). systemd is
  /// told STOPPING=1, or RELOADING=1 when a daemon of a new configuration follows.
  void Stop(StopReason reason = StopReason::kShutdown);

  /// After Run(): a cancelled solve has not reached its next cancellation check yet. Destroying
  /// the daemon waits for it; a process that is exiting need not (its state is on disk).
  bool SolveStillRunning() const;

  const DaemonConfig& config() const { return config_; }
  const std::filesystem::path& state_dir() const;
  EstimatorStatus CurrentStatus() const;
  DaemonCounters counters() const;

 private:
  explicit Daemon(DaemonConfig config);
  void OnEvent(const ChannelEvent& event);
  /// The control socket on the running estimator. Errors: the socket cannot be bound.
  Status StartControl();
  /// Ends every control request in progress and closes the socket (any thread).
  void StopControl();

  struct Parts;
  DaemonConfig config_;
  bool replay_ = false;
  bool control_socket_ = true;
  std::optional<double> replay_speed_;
  std::unique_ptr<Parts> parts_;
  std::atomic<bool> stop_requested_{false};
};

}  // namespace radcal::daemon

// RadarChannel: the online calibration of one radar against the camera, as the estimator thread
// drives it: its sliding window, its excitation monitor, when to solve, and its supervisor.
//
// The channel is fed measurements and ticks with the daemon's time passed in; it never reads a
// clock, runs a solver or touches a file. A tick (once a second) trims the window, evaluates the
// monitor and, when the motion shows every parameter, the window spans at least `min_span`, the
// cooldown since the last solve has passed and the channel is not paused, hands back a job for the
// calibration worker. With a factory calibration, which every solve takes as its prior, the
// rotation and translation need not be shown: the prior holds what the motion leaves open (a car
// on a plane never shows the radar's height), and the solve names the directions it held. The
// outcome comes back through OnOutcome, which hands it to the supervisor and returns its events
// (accepted, rejected, drift, adoption) for the daemon to log and persist.
//
// Several radars share one camera: each channel keeps its own window with its own copy of the
// camera poses (a few hundred kilobytes a minute), so that each is solved on its own.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/core/time.hpp"
#include "radcal/daemon/calibration_worker.hpp"
#include "radcal/online/calibration_supervisor.hpp"
#include "radcal/online/excitation_monitor.hpp"
#include "radcal/online/sliding_window.hpp"

namespace radcal::daemon {

struct RadarChannelOptions {
  /// [a-z0-9_-]+, unique among the daemon's radars.
  std::string name = "radar0";
  online::SlidingWindowOptions window;
  online::ExcitationMonitorOptions monitor;
  /// The pipeline run on each snapshot.
  calib::CalibrationOptions calibration;
  online::CalibrationSupervisorOptions supervisor;
  /// The factory / initial calibration (read-only; the supervisor starts calibrated on it).
  std::optional<online::CalibrationEstimate> factory;
  /// Least time between two snapshots that are solved.
  Duration cooldown = std::chrono::seconds(60);
  /// Least span of a window that is solved (the monitor's own minimum is lower: it judges motion).
  Duration min_span = std::chrono::seconds(60);

  bool IsValid(std::string* error) const;
};

/// Why the last tick did not start a solve, for the status display.
enum class SolveGate { kStarted, kMotion, kSpan, kCooldown, kWorkerBusy, kPaused };
const char* ToString(SolveGate gate);

class RadarChannel {
 public:
  /// `options` must be valid (asserted).
  explicit RadarChannel(RadarChannelOptions options);

  online::Admission AddRadarFrame(RadarFrame frame);
  online::Admission AddCameraPose(const StampedPose& pose);

  /// Trims the window to `now`, evaluates the monitor, and returns a job when a solve is due
  /// (`worker_idle`: the worker can take one now). `id` numbers the job.
  std::optional<CalibrationJob> Tick(Timestamp now, bool worker_idle, std::uint64_t id);
  /// A solve on demand (radcal recalibrate): the next tick starts one when the window has data,
  /// whatever the monitor and the cooldown say.
  void RequestSolve() { solve_requested_ = true; }
  void Pause() { paused_ = true; }
  void Resume() { paused_ = false; }
  bool paused() const { return paused_; }

  /// The supervisor's events for a finished solve of this channel.
  std::vector<online::SupervisorEvent> OnOutcome(const CalibrationOutcome& outcome, Timestamp now);

  const std::string& name() const { return options_.name; }
  const RadarChannelOptions& options() const { return options_; }
  const online::SlidingWindow& window() const { return window_; }
  online::CalibrationSupervisor& supervisor() { return supervisor_; }
  const online::CalibrationSupervisor& supervisor() const { return supervisor_; }
  /// The monitor's last report (empty before the first tick).
  const std::optional<online::ExcitationReport>& last_report() const { return last_report_; }
  SolveGate last_gate() const { return last_gate_; }
  std::uint64_t solves_started() const { return solves_started_; }
  /// The last finished solve's report, for the status display.
  const std::optional<calib::CalibrationReport>& last_solve() const { return last_solve_; }

 private:
  RadarChannelOptions options_;
  online::SlidingWindow window_;
  online::ExcitationMonitor monitor_;
  online::CalibrationSupervisor supervisor_;
  std::optional<online::ExcitationReport> last_report_;
  std::optional<Timestamp> last_snapshot_;
  std::optional<calib::CalibrationReport> last_solve_;
  SolveGate last_gate_ = SolveGate::kMotion;
  std::uint64_t solves_started_ = 0;
  bool solve_requested_ = false;
  bool paused_ = false;
};

}  // namespace radcal::daemon

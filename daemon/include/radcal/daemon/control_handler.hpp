// ControlHandler: the protocol of radcald's control socket (control_server.hpp moves its lines).
//
// Requests are JSON objects with a "command" and, optionally, a "radar" (a configured radar's
// name):
//   {"command":"status"}        the state of every radar (or of the one named), see StatusJson
//   {"command":"recalibrate"}   solve the current window at the next tick, whatever the monitor
//   {"command":"approve"}       adopt the candidate waiting under the hold policy
//   {"command":"reject"}        discard that candidate, keep the active calibration
//   {"command":"rollback","n":N} back to the N-th previous active calibration (0: the factory one)
//   {"command":"pause"} / {"command":"resume"}   no automatic solves while paused
// Without "radar", status, recalibrate, pause and resume act on every radar; approve, reject and
// rollback change what the vehicle's perception uses, so with several radars they need the radar
// named. Replies are {"ok":true, ...} or {"ok":false,"error":"..."}: an unknown command or radar,
// a malformed field, a supervisor that refuses (approve while not drifted, rollback beyond the
// history) are all error replies, never an exception out of Handle.
//
// Threads. The status is the estimator's last published copy (Estimator::CurrentStatus), read
// at once. Every other command runs on the estimator thread through Estimator::Post, between two
// measurements, and Handle waits for its result up to command_timeout. Events of a command
// (approve, rollback) go through Estimator::EmitCommandEvent to the daemon's event sink, which
// logs them, appends them to the history and rewrites active.json, as it does for a solve's.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "radcal/core/time.hpp"
#include "radcal/daemon/estimator.hpp"
#include "radcal/daemon/radar_channel.hpp"

namespace radcal::daemon {

struct ControlHandlerOptions {
  /// Longest wait for the estimator thread to run a command. Short: the control socket serves
  /// every client on one thread.
  Duration command_timeout = std::chrono::seconds(2);
};

/// The status reply's members (without "ok") for `status`:
///   data_time_s, ticks, ended, camera {source health, last_pose_age_s},
///   radars [ {name, state, paused, solve_gate, active (null when uncalibrated:
///   rotation_vector_deg, rotation_3sigma_deg, translation_m, translation_3sigma_m, time_offset_s,
///   time_offset_3sigma_s, scale, scale_3sigma, scale_estimated, held_directions, window),
///   groups {rotation, translation, time_offset, scale: status, bound_3sigma, unit, progress,
///   motion_shown, motion_needed}, ready, motion_needed [words], counters {windows_seen,
///   windows_accepted, solves_started, rejections {reason: count}, window {radar, camera, ...},
///   source {health}}, last_radar_frame_age_s} ].
/// Ages are in daemon time, against data_time_s; null before the first sample.
nlohmann::json StatusJson(const EstimatorStatus& status);

class ControlHandler {
 public:
  /// `estimator` runs `channels` (in the estimator's order); both must outlive the handler and
  /// every command it posted.
  ControlHandler(Estimator* estimator, std::vector<RadarChannel*> channels,
                 ControlHandlerOptions options = {});
  ~ControlHandler();

  /// The reply to one request (any thread; the control server's).
  nlohmann::json Handle(const nlohmann::json& request);

  /// Ends every wait for the estimator at once with an error reply, and refuses later commands:
  /// the daemon is stopping and its estimator thread may never run them.
  void Shutdown();

 private:
  struct Rendezvous;

  nlohmann::json Status(const std::vector<std::size_t>& radars) const;
  /// Runs `command` (on the estimator thread) on each of `radars` and waits for the replies.
  nlohmann::json RunOnEstimator(const std::string& command, const nlohmann::json& request,
                                const std::vector<std::size_t>& radars);

  Estimator* estimator_;
  std::vector<RadarChannel*> channels_;
  ControlHandlerOptions options_;
  std::shared_ptr<Rendezvous> rendezvous_;
};

}  // namespace radcal::daemon

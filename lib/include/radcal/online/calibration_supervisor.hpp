// CalibrationSupervisor: the decisions of the online calibration of one radar, window by window.
//
// The daemon calibrates a window of data (calib::Calibrate) and hands the report to the
// supervisor, which decides what the report changes: the gate (acceptance_gate.hpp) rejects what is
// not good enough, the drift detector (drift_detector.hpp) compares what passes with the active
// calibration, and the fusion (calibration_fusion.hpp) folds consistent windows into it. Nothing
// here runs a solver, reads a clock or a file: time comes in with every call and the answers are
// events for the caller to log, count and publish.
//
// States:
//   uncalibrated  no active calibration (no factory calibration was given, or it was rolled back
//                 to while absent). The first accepted window is adopted at once.
//   calibrated    an active calibration; accepted windows consistent with it are fused into it.
//   suspect       the last accepted window(s) differed from the active calibration, not yet
//                 confirmed. A suspect window is NOT fused into the active calibration; a
//                 consistent window clears the suspicion (and is fused), back to calibrated.
//   drifted       drift confirmed, only under AdoptionPolicy::kHold: the candidate (the fusion of
//                 the post-drift windows that agree with each other) waits for Approve() or
//                 Reject(). Windows that agree with it are fused into it; a window consistent with
//                 the active calibration clears the drift (back to calibrated), and a differing
//                 window that disagrees with the candidate starts a new suspicion (suspect).
// Under AdoptionPolicy::kAdopt (default) confirmed drift adopts the candidate at once: it becomes
// the active calibration and the reference of the next drift tests, and the state is calibrated.
//
// Events, in the order they happen within one call, each with the time given to the call, the
// state after it, a reason in words and the estimate where there is one:
//   calibration_rejected   the gate's verdict (rejection: the code; counted per code);
//   calibration_accepted   the window passed the gate (estimate: the window's);
//   drift_suspected        the window differs from the active calibration (estimate: the window's);
//   drift_confirmed        `confirmations` agreeing windows differ (estimate: the candidate);
//   calibration_adopted    a new active calibration: the first window, a confirmed candidate, or an
//                          approved one (estimate: the new active calibration);
//   rollback               Rollback() (estimate: the new active calibration, none when it is none).
// A window fused into the active calibration gives calibration_accepted alone; the active
// calibration after it is active().
//
// History. The factory calibration (the configuration's, given at construction) is read-only and
// always kept; with one the supervisor starts calibrated on it. Every active calibration that is
// replaced (by adoption or rollback) is kept, most recent first, up to max_history.
// Rollback(n) returns to the n-th previous active calibration (n = 1 the one before the current,
// n = 0 the factory calibration, or no calibration when there is none).
//
// Status per parameter group (rotation, translation, time offset, scale), for a display: from
// the active calibration's covariance, held directions included (a direction only the prior knows
// is not known better than the prior), the group's 3-sigma bound (the largest over its axes);
// accepted when that bound is below 3 x the gate's stddev limit and at least one accepted window
// went into the active calibration; converging when windows were seen but it is not accepted yet;
// not_accepted before any window. The progress figure is limit / sigma clipped to [0, 1]. The
// scale's limit is max_scale_stddev_fraction of the scale, and a scale that was not estimated
// (metric egomotion) counts as known exactly.
#pragma once

#include <array>
#include <cstddef>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "radcal/calib/calibration_pipeline.hpp"
#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/online/acceptance_gate.hpp"
#include "radcal/online/calibration_estimate.hpp"
#include "radcal/online/calibration_fusion.hpp"
#include "radcal/online/drift_detector.hpp"

namespace radcal::online {

enum class SupervisorState { kUncalibrated, kCalibrated, kSuspect, kDrifted };
/// "uncalibrated", "calibrated", "suspect", "drifted".
const char* ToString(SupervisorState state);

enum class AdoptionPolicy { kAdopt, kHold };
/// "adopt", "hold".
const char* ToString(AdoptionPolicy policy);

enum class SupervisorEventKind {
  kCalibrationAccepted,
  kCalibrationRejected,
  kDriftSuspected,
  kDriftConfirmed,
  kCalibrationAdopted,
  kRollback
};
/// "calibration_accepted", "calibration_rejected", "drift_suspected", "drift_confirmed",
/// "calibration_adopted", "rollback".
const char* ToString(SupervisorEventKind kind);

struct SupervisorEvent {
  SupervisorEventKind kind = SupervisorEventKind::kCalibrationAccepted;
  Timestamp time;
  /// The state after the event.
  SupervisorState state = SupervisorState::kUncalibrated;
  /// kNone except for calibration_rejected.
  RejectionReason rejection = RejectionReason::kNone;
  std::string reason;
  std::optional<CalibrationEstimate> estimate;

  /// "12.500 s calibration_rejected (degenerate) -> calibrated: <reason>".
  std::string Describe() const;
};

struct CalibrationSupervisorOptions {
  AcceptanceGateOptions gate;
  DriftDetectorOptions drift;
  AdoptionPolicy policy = AdoptionPolicy::kAdopt;
  /// Previous active calibrations kept for Rollback (the factory one is kept besides).
  std::size_t max_history = 16;
  /// The scale's stddev limit for its status, as a fraction of the scale (the gate does not test
  /// the scale: it belongs to the egomotion source).
  double max_scale_stddev_fraction = 0.01;

  bool IsValid(std::string* error) const;
  /// One line with every option, for logs.
  std::string Describe() const;
};

enum class GroupStatus { kNotAccepted, kConverging, kAccepted };
/// "not_accepted", "converging", "accepted".
const char* ToString(GroupStatus status);

struct GroupProgress {
  GroupStatus status = GroupStatus::kNotAccepted;
  /// 3 sigma of the group in the active calibration [rad, m, s, scale]; infinite without one.
  double bound_3sigma = 0.0;
  /// limit / sigma clipped to [0, 1]; 0 without an active calibration.
  double progress = 0.0;
};

struct CalibrationProgress {
  GroupProgress rotation;
  GroupProgress translation;
  GroupProgress time_offset;
  GroupProgress scale;

  /// "rotation accepted (3 sigma 0.41 deg, 100 %), translation converging (...), ...".
  std::string Describe() const;
};

class CalibrationSupervisor {
 public:
  /// `options` must be valid (asserted). With a factory calibration the supervisor starts
  /// calibrated on it.
  explicit CalibrationSupervisor(const CalibrationSupervisorOptions& options = {},
                                 std::optional<CalibrationEstimate> factory = std::nullopt);

  /// One window's report, the window's bounds (camera clock) and the time of the call.
  std::vector<SupervisorEvent> OnCalibration(const calib::CalibrationReport& report,
                                             Timestamp window_begin, Timestamp window_end,
                                             Timestamp now);

  /// Drifted (hold policy): adopt the candidate (calibration_adopted). kFailedPrecondition in any
  /// other state.
  Result<SupervisorEvent> Approve(Timestamp now);
  /// Drifted (hold policy): discard the candidate and keep the active calibration, back to
  /// calibrated (windows that still differ will raise a new suspicion): a calibration_rejected
  /// event (kRejectedByOperator, counted) carrying the discarded candidate. kFailedPrecondition in
  /// any other state.
  Result<SupervisorEvent> Reject(Timestamp now);
  /// To the n-th previous active calibration (see the header comment); the current one becomes
  /// the most recent previous one. kOutOfRange for n > history().size().
  Result<SupervisorEvent> Rollback(std::size_t n, Timestamp now);

  /// Resumes after a restart from what the caller persisted: the active calibration (none only
  /// when uncalibrated), the state, and in state drifted the candidate waiting for approval.
  /// Suspect windows are not persisted: state suspect resumes as calibrated. The factory
  /// calibration and the options stay those of the constructor; history and counters are reset.
  /// kInvalidArgument when the three do not fit together (uncalibrated with an active
  /// calibration, another state without one, drifted without a candidate or under kAdopt).
  Status Restore(const std::optional<CalibrationEstimate>& active, SupervisorState state,
                 const std::optional<CalibrationEstimate>& candidate = std::nullopt);

  SupervisorState state() const { return state_; }
  /// The calibration in use and the reference of the drift tests; nullptr when uncalibrated.
  const CalibrationEstimate* active() const;
  /// The candidate of a suspicion or confirmed drift; nullptr without one.
  const CalibrationEstimate* candidate() const;
  const std::optional<CalibrationEstimate>& factory() const { return factory_; }
  /// Previous active calibrations, most recent first (Rollback(n) goes to history()[n - 1]).
  const std::deque<CalibrationEstimate>& history() const { return history_; }
  CalibrationProgress Progress() const;

  /// Windows given to OnCalibration, accepted by the gate, and rejected per reason (indexed by
  /// RejectionReason).
  std::size_t windows_seen() const { return windows_seen_; }
  std::size_t windows_accepted() const { return windows_accepted_; }
  const std::array<std::size_t, kRejectionReasonCount>& rejections() const { return rejections_; }

  /// One line for logs: state, active calibration, counters.
  std::string Describe() const;

  const CalibrationSupervisorOptions& options() const { return options_; }

 private:
  SupervisorEvent Adopt(const CalibrationFusion& candidate, std::size_t windows, Timestamp now,
                        std::string reason);
  SupervisorEvent Event(SupervisorEventKind kind, Timestamp now, std::string reason,
                        std::optional<CalibrationEstimate> estimate) const;

  CalibrationSupervisorOptions options_;
  AcceptanceGate gate_;
  DriftDetector drift_;
  std::optional<CalibrationEstimate> factory_;
  SupervisorState state_ = SupervisorState::kUncalibrated;
  /// The active calibration as a fusion (empty when uncalibrated).
  CalibrationFusion active_;
  /// Accepted windows fused into the active calibration.
  std::size_t active_windows_ = 0;
  std::deque<CalibrationEstimate> history_;
  std::size_t windows_seen_ = 0;
  std::size_t windows_accepted_ = 0;
  std::array<std::size_t, kRejectionReasonCount> rejections_{};
};

}  // namespace radcal::online

// The names the daemon's persisted state is written in: the calibration state of a radar, the
// events of its history and the radar names that name its folders.
//
// They are part of two file formats (active.json and history.jsonl, see state_store.hpp) that
// outlive any one build of the daemon, so every value has one fixed lower-case spelling and
// reading an unknown spelling is an error, never a default.
//
// State of one radar, after the event that set it:
//   uncalibrated  no calibration of this daemon is in use (the factory calibration, if any, is
//                 read-only configuration and not part of the state)
//   calibrated    the active calibration agrees with what the data shows
//   suspect       recent windows disagree with the active calibration; not yet confirmed
//   drifted       the disagreement is confirmed: the mounting moved since the calibration
#pragma once

#include <optional>
#include <string_view>

namespace radcal::state {

enum class DaemonState { kUncalibrated, kCalibrated, kSuspect, kDrifted };

/// What happened, as history.jsonl records it.
enum class HistoryEvent {
  kCalibrationAccepted,  // a window gave a calibration that passed every gate
  kCalibrationRejected,  // a window gave no usable calibration (degenerate, failed, gated out)
  kDriftSuspected,       // a window disagrees with the active calibration
  kDriftConfirmed,       // enough windows disagree: the mounting moved
  kCalibrationAdopted,   // a calibration became the active one
  kRollback              // the active calibration was replaced by an earlier one
};

/// "uncalibrated", "calibrated", "suspect", "drifted".
std::string_view ToString(DaemonState state);
std::optional<DaemonState> DaemonStateFromString(std::string_view text);

/// "calibration_accepted", "calibration_rejected", "drift_suspected", "drift_confirmed",
/// "calibration_adopted", "rollback".
std::string_view ToString(HistoryEvent event);
std::optional<HistoryEvent> HistoryEventFromString(std::string_view text);

/// A radar's name names its folder in the state directory: 1 to 255 characters of [a-z0-9_-]
/// (the configuration's rule), so it is a file name and never ".", ".." or hidden.
bool IsValidRadarName(std::string_view name);

}  // namespace radcal::state

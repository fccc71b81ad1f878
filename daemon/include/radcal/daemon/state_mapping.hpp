// The daemon's classes as the state directory stores them (state/state_store.hpp): an estimate
// as a result.json-shaped object, a supervisor event as a history line, a supervisor as the
// active.json that lets a restarted daemon resume.
//
// An estimate's object has the main members of `radcal calibrate`'s result.json, with the same
// names and meaning, so that any reader of result.json (and `radcal calibrate --prior`) reads it:
//   "status": "ok", "T_cam_radar", "time_offset_s", "scale", "scale_estimated",
//   "stddev" {rotation_deg[3], translation_m[3], time_offset_s, scale},
//   "covariance" {parameters, units, matrix 7x7 of (rot [rad], t [m], tau [s])},
//   "held_at_prior" [ {kind, direction_c} ], "window" {begin_s, end_s} (camera clock)
// and reads back exactly (numbers in their shortest round-trip form): the resume object of
// active.json holds the active calibration, the drift candidate and the factory one this way.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "radcal/core/result.hpp"
#include "radcal/daemon/estimator.hpp"
#include "radcal/online/calibration_estimate.hpp"
#include "radcal/online/calibration_supervisor.hpp"
#include "radcal/state/state_store.hpp"

namespace radcal::daemon {

nlohmann::json EstimateJson(const online::CalibrationEstimate& estimate);
/// The inverse of EstimateJson. Errors (kParseError): a member missing or of the wrong type, a
/// rotation that is none, a covariance that is not 7 x 7.
Result<online::CalibrationEstimate> EstimateFromJson(const nlohmann::json& json);

state::DaemonState ToDaemonState(online::SupervisorState state);
online::SupervisorState ToSupervisorState(state::DaemonState state);

/// The history line of one event: the window's result.json object for calibration_accepted and
/// calibration_rejected (when the event comes from a solve), the event's estimate otherwise.
/// time_s is the window's end (camera clock); for events of a command, the event's time.
state::HistoryEntry HistoryEntryOf(const ChannelEvent& event);

/// active.json of a supervisor: the active calibration (null when uncalibrated) and, in "resume",
/// the active calibration, the candidate waiting for approval and the state, for ResumeSupervisor.
state::ActiveCalibration ActiveCalibrationOf(const online::CalibrationSupervisor& supervisor,
                                             Timestamp time);

/// Restores a supervisor from its stored active.json. Errors: a resume object that does not
/// parse or does not fit the supervisor's options (e.g. a stored candidate under the adopt
/// policy); the supervisor is unchanged then.
Status ResumeSupervisor(const state::ActiveCalibration& stored,
                        online::CalibrationSupervisor* supervisor);

}  // namespace radcal::daemon

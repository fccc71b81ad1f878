// StateStore: the daemon's state directory, what survives a restart, a crash or a power loss.
//
// The daemon must come back after any stop with the calibration it was using and the state it
// was in, and must never start from a half-written file. Layout (one folder per radar, named by
// the radar's name, so that a radar's state can be copied or removed as one folder):
//   <directory>/                   mode 0750, created by Open() when missing
//     <radar>/                     mode 0750, created by the first write for that radar
//       active.json                the calibration in use and the state (below), replaced
//                                  atomically: temporary file in the same folder, write, fsync,
//                                  rename, fsync of the folder (io/atomic_file.hpp)
//       history.jsonl              every event, appended and fsynced (history_log.hpp)
//
// active.json is the result.json object of `radcal calibrate` (calib/calibration_json.hpp) with
// the daemon's members beside its own:
//   "state_format_version": 1      the layout of this file
//   "radar": "<name>"              must match the folder
//   "state": "calibrated"          DaemonState name
//   "time_s": 1700000012.5...      camera clock of the event that set the state, exact decimal
//   "resume": {...}                what the daemon needs to resume beside the calibration (the
//                                  drift reference, the fused covariance, previous calibrations
//                                  for a rollback, ...), any JSON value, opaque to the store
// Because the calibration's own members stay at the top level, an active.json is also a valid
// --prior / --initial-guess / --reference of `radcal calibrate`. With no calibration (state
// uncalibrated) only the daemon's members are there. The factory calibration is read-only
// configuration and is never stored here.
//
// The store knows nothing of the estimator: it takes and returns JSON objects and plain fields,
// and the daemon maps them to its classes. Numbers in those objects are written in the shortest
// text that reads back to the same double; NaN and infinities become null (as in result.json).
//
// Load() returns exactly what the last completed writes stored. An interrupted active.json write
// leaves the previous file in place and a temporary file beside it, which Open() removes once its
// writing process is gone; an interrupted append leaves a torn history line, which is skipped and
// repaired (history_log.hpp). One writer per radar at a time; different radars may be written
// from different threads.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/state/daemon_state.hpp"
#include "radcal/state/history_log.hpp"

namespace radcal::state {

/// What active.json holds for one radar.
struct ActiveCalibration {
  DaemonState state = DaemonState::kUncalibrated;
  /// Camera clock: the end of the window of the event that set the state.
  Timestamp time;
  /// The result.json object of the calibration in use, or null when there is none. Required
  /// unless the state is uncalibrated; may not use the daemon's member names above.
  nlohmann::json calibration;
  /// What the daemon needs to resume (see above); null when nothing.
  nlohmann::json resume;

  friend bool operator==(const ActiveCalibration&, const ActiveCalibration&) = default;
};

/// Everything stored for one radar.
struct RadarState {
  std::string radar;
  /// Absent until the first WriteActive for this radar.
  std::optional<ActiveCalibration> active;
  HistoryContents history;
};

struct StoredState {
  /// One per radar folder, sorted by name.
  std::vector<RadarState> radars;

  /// The radar's state, or null when nothing is stored for it.
  const RadarState* Find(std::string_view radar) const;
};

class StateStore {
 public:
  /// The file names inside a radar's folder.
  static constexpr const char* kActiveFileName = "active.json";
  static constexpr const char* kHistoryFileName = "history.jsonl";
  static constexpr int kStateFormatVersion = 1;

  /// Opens the state directory, creating it and any missing parent with mode 0750 (exactly, not
  /// filtered by the umask), and removes the temporary files of active.json writes whose process
  /// died. Errors: kInvalidArgument for an empty path, kFailedPrecondition when the path exists
  /// and is no directory, kIoError when it cannot be created; the message names the path.
  static Result<StateStore> Open(const std::filesystem::path& directory);

  const std::filesystem::path& directory() const { return directory_; }
  std::filesystem::path RadarDirectory(std::string_view radar) const;
  std::filesystem::path ActivePath(std::string_view radar) const;
  std::filesystem::path HistoryPath(std::string_view radar) const;

  /// Every radar folder of the directory (other entries are ignored).
  /// Errors: LoadRadar's for any radar, kIoError when the directory cannot be listed.
  Result<StoredState> Load() const;

  /// One radar's state; a radar with no folder yet has an empty one. Errors, all with the path:
  /// kInvalidArgument for an invalid name; kParseError for an active.json that is no valid state
  /// file (not JSON, an unsupported state_format_version, another radar's name, an unknown
  /// state, an inexact time_s, a calibrated state without calibration); kIoError when a file
  /// cannot be read. Damaged history lines are no error: they are in history.problems.
  Result<RadarState> LoadRadar(std::string_view radar) const;

  /// Replaces the radar's active.json (creating the radar's folder). Errors: kInvalidArgument for
  /// an invalid radar name or calibration (see ActiveCalibration), io::WriteFileAtomically's.
  Status WriteActive(std::string_view radar, const ActiveCalibration& active) const;

  /// Appends to the history of entry.radar (creating the radar's folder). Errors: kInvalidArgument
  /// for an invalid radar name or calibration, AppendHistoryFile's.
  Status AppendHistory(const HistoryEntry& entry) const;

 private:
  explicit StateStore(std::filesystem::path directory) : directory_(std::move(directory)) {}

  std::filesystem::path directory_;
};

}  // namespace radcal::state

// history.jsonl: the append-only log of what the daemon decided for one radar, and how it is read
// back after a crash.
//
// One JSON object per line, in the order the events happened:
//   {"time_s":1700000012.500000000,"calibration":{...},"event":"calibration_accepted",
//    "radar":"front","reason":"...","state":"calibrated"}
//   time_s       camera-clock time of the event (the end of the window it comes from), decimal
//                seconds written exactly from the int64 nanoseconds (io/decimal_time.hpp) and read
//                back from the number's text, never through a double
//   event        daemon_state.hpp's HistoryEvent names
//   state        the radar's state after the event (DaemonState names)
//   radar        the radar's name
//   reason       why, in words
//   calibration  the result.json object of the calibration the event concerns; absent when none
// Members other than these are ignored on reading, so that later versions may add some.
//
// Durability. Every entry is appended with a single write(2) of the whole line, newline included,
// to a file opened O_APPEND, then fsync(2)ed: an entry is committed once its newline is on disk.
// A crash (kill -9, power loss) in the middle of an append can leave a torn last line: no newline,
// or (after a power loss on some file systems) bytes that are no JSON. Reading reports such a last
// line as a torn tail and skips it; the next append truncates it away first, so the file stays
// valid JSONL. Anything wrong on a line before the last one cannot come from an interrupted append
// (a later append followed it): it is reported with its line number and skipped, and the file is
// left as it is, so that nothing written after it is lost.
//
// One writer per file at a time (the daemon's thread of that radar); readers may run at any time
// and see whole lines, or a torn tail that they skip.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/time.hpp"
#include "radcal/state/daemon_state.hpp"

namespace radcal::state {

struct HistoryEntry {
  /// Camera clock: the end of the window the event comes from. Written as "time_s".
  Timestamp time;
  HistoryEvent event = HistoryEvent::kCalibrationAccepted;
  /// The radar's state after the event.
  DaemonState state = DaemonState::kUncalibrated;
  std::string radar;
  std::string reason;
  /// The result.json object (calib::CalibrationResultJson) the event concerns, or null.
  nlohmann::json calibration;

  friend bool operator==(const HistoryEntry&, const HistoryEntry&) = default;
};

/// A line that gave no entry.
struct HistoryProblem {
  /// 1-based line number in the file.
  std::size_t line = 0;
  /// The last line, cut short by an interrupted append (no newline, or no JSON): the next append
  /// removes it. False: a damaged line before the last one, left in the file.
  bool torn_tail = false;
  /// "<file>:<line>: <what is wrong>".
  std::string message;
};

struct HistoryContents {
  std::vector<HistoryEntry> entries;
  std::vector<HistoryProblem> problems;
};

/// The line of `entry` with its newline. Errors (kInvalidArgument): a radar name that
/// IsValidRadarName refuses, a calibration that is neither null nor a JSON object. Strings that
/// are no valid UTF-8 are written with U+FFFD in place of the bad bytes.
Result<std::string> FormatHistoryLine(const HistoryEntry& entry);

/// Parses the text of a history file (`source` names it in the messages). Never fails: every line
/// is an entry or a problem. With a `radar`, an entry of another radar is a problem too.
HistoryContents ParseHistory(std::string_view text, std::string_view source,
                             std::string_view radar = {});

/// Reads a history file (ParseHistory); a file that does not exist is an empty history.
/// Errors (kIoError): the file exists but cannot be read; the message names the path.
Result<HistoryContents> ReadHistoryFile(const std::filesystem::path& path,
                                        std::string_view radar = {});

/// Appends `entry` to the history file at `path`, creating it (and making its name durable with an
/// fsync of the folder) when it does not exist, after truncating a torn tail away. The folder must
/// exist. Errors: FormatHistoryLine's, kIoError with the path and the failing step.
Status AppendHistoryFile(const std::filesystem::path& path, const HistoryEntry& entry);

}  // namespace radcal::state

// Recording a CAN bus into a candump log, for replaying a drive later.
//
// The recorder pulls frames from a CanTransport and appends each to a CandumpLogWriter as it
// arrives (see candump_log_writer.hpp for why lines are written one by one). It stops when the
// requested duration has passed on its clock, when the caller raises the stop flag (a signal
// handler), or when the transport's stream ends; a transport error ends the recording with that
// error, and the log keeps every frame received before it. Receive waits at most poll_interval,
// which bounds how late a stop or the end of the duration is noticed.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "radcal/can/can_transport.hpp"
#include "radcal/core/result.hpp"
#include "radcal/platform/clock.hpp"

namespace radcal::can {

struct CandumpRecorderOptions {
  /// Stop after this long (> 0); std::nullopt records until stopped or the stream ends.
  std::optional<Duration> duration;
  /// Longest wait for one frame (> 0): the reaction time to a stop request.
  Duration poll_interval = std::chrono::milliseconds(100);

  bool IsValid(std::string* why = nullptr) const;
};

enum class RecordingEnd { kDurationElapsed, kStopRequested, kEndOfStream };

const char* ToString(RecordingEnd end);

struct CandumpRecording {
  std::uint64_t frames_written = 0;
  /// Frames that io::FormatCandumpLine rejected (skipped; SocketCAN never delivers such frames).
  std::uint64_t unwritable_frames = 0;
  RecordingEnd end = RecordingEnd::kEndOfStream;
  /// Clock time from the start to the end of the recording.
  Duration elapsed{0};
};

/// Records `transport` into a new candump log at `path` (which must not exist). `stop` (if not
/// null) is polled between frames; `clock` (if not null) replaces the steady clock. `options`
/// must be valid (asserted). Errors: those of CandumpLogWriter::Create and Append (kIoError), and
/// a transport error, prefixed with the number of frames already written.
Result<CandumpRecording> RecordCandump(CanTransport& transport, const std::filesystem::path& path,
                                       const CandumpRecorderOptions& options,
                                       const std::atomic<bool>* stop = nullptr,
                                       platform::Clock* clock = nullptr);

}  // namespace radcal::can

#include "radcal/can/candump_recorder.hpp"

#include <algorithm>
#include <cassert>

#include "radcal/can/candump_log_writer.hpp"

namespace radcal::can {

bool CandumpRecorderOptions::IsValid(std::string* why) const {
  std::string problem;
  if (duration && *duration <= Duration::zero()) {
    problem = "duration must be positive";
  } else if (poll_interval <= Duration::zero()) {
    problem = "poll_interval must be positive";
  }
  if (why != nullptr) *why = problem;
  return problem.empty();
}

const char* ToString(RecordingEnd end) {
  switch (end) {
    case RecordingEnd::kDurationElapsed:
      return "duration elapsed";
    case RecordingEnd::kStopRequested:
      return "stop requested";
    case RecordingEnd::kEndOfStream:
      return "end of stream";
  }
  return "?";
}

Result<CandumpRecording> RecordCandump(CanTransport& transport, const std::filesystem::path& path,
                                       const CandumpRecorderOptions& options,
                                       const std::atomic<bool>* stop, platform::Clock* clock) {
  assert(options.IsValid());
  platform::SteadyClock steady_clock;
  platform::Clock& time = clock != nullptr ? *clock : steady_clock;
  Result<std::unique_ptr<CandumpLogWriter>> writer = CandumpLogWriter::Create(path);
  if (!writer.ok()) return writer.error();

  CandumpRecording recording;
  const Timestamp start = time.Now();
  const std::optional<Timestamp> end_time =
      options.duration ? std::optional<Timestamp>(start + *options.duration) : std::nullopt;
  while (true) {
    if (stop != nullptr && stop->load()) {
      recording.end = RecordingEnd::kStopRequested;
      break;
    }
    Duration wait = options.poll_interval;
    if (end_time) {
      const Timestamp now = time.Now();
      if (now >= *end_time) {
        recording.end = RecordingEnd::kDurationElapsed;
        break;
      }
      wait = std::min(wait, *end_time - now);
    }
    Result<CanReception> reception = transport.Receive(wait);
    if (!reception.ok()) {
      (void)(*writer)->Close();  // keep what was recorded; the transport error is the news
      return Error{reception.error().code, "recording stopped after " +
                                               std::to_string(recording.frames_written) +
                                               " frames: " + reception.error().message};
    }
    if (reception->kind == CanReception::Kind::kEndOfStream) {
      recording.end = RecordingEnd::kEndOfStream;
      break;
    }
    if (reception->kind == CanReception::Kind::kTimeout) continue;
    const Status appended = (*writer)->Append(reception->record);
    if (appended.ok()) {
      ++recording.frames_written;
    } else if (appended.error().code == ErrorCode::kInvalidArgument) {
      ++recording.unwritable_frames;
    } else {
      return appended.error();
    }
  }
  recording.elapsed = time.Now() - start;
  if (Status closed = (*writer)->Close(); !closed.ok()) return closed.error();
  return recording;
}

}  // namespace radcal::can

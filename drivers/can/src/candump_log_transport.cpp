#include "radcal/can/candump_log_transport.hpp"

#include <cassert>
#include <cmath>
#include <utility>

namespace radcal::can {

bool CandumpReplayOptions::IsValid(std::string* why) const {
  std::string problem;
  if (pace != ReplayPace::kAsFastAsPossible && pace != ReplayPace::kRecorded) {
    problem = "unknown pace";
  } else if (!std::isfinite(speed) || speed <= 0) {
    problem = "speed must be a positive finite factor, got " + std::to_string(speed);
  }
  if (why != nullptr) *why = problem;
  return problem.empty();
}

CandumpLogTransport::CandumpLogTransport(std::vector<io::CandumpRecord> records,
                                         const CandumpReplayOptions& options,
                                         platform::Clock* clock)
    : records_(std::move(records)),
      options_(options),
      clock_(clock != nullptr ? clock : &steady_clock_) {
  assert(options_.IsValid());
  if (options_.pace == ReplayPace::kRecorded) pacer_.emplace(options_.speed, clock_);
}

Result<std::unique_ptr<CandumpLogTransport>> CandumpLogTransport::Open(
    const std::filesystem::path& path, const CandumpReplayOptions& options,
    platform::Clock* clock) {
  if (std::string why; !options.IsValid(&why)) {
    return Error{ErrorCode::kInvalidArgument, "candump replay of " + path.string() + ": " + why};
  }
  Result<io::CandumpLog> log = io::ReadCandumpLog(path, io::CandumpReadMode::kCollectErrors);
  if (!log.ok()) return log.error();
  auto transport = std::make_unique<CandumpLogTransport>(std::move(log->records), options, clock);
  transport->line_errors_ = std::move(log->line_errors);
  return transport;
}

Result<CanReception> CandumpLogTransport::Receive(Duration timeout) {
  assert(timeout >= Duration::zero());
  if (next_ == records_.size()) return CanReception{CanReception::Kind::kEndOfStream, {}};
  if (pacer_) {
    const Timestamp due = pacer_->DueTime(records_[next_].stamp);
    const Timestamp now = clock_->Now();
    if (due - now > timeout) {
      clock_->SleepUntil(now + timeout);
      return CanReception{CanReception::Kind::kTimeout, {}};
    }
    if (due > now) clock_->SleepUntil(due);
  }
  return CanReception{CanReception::Kind::kFrame, records_[next_++]};
}

}  // namespace radcal::can

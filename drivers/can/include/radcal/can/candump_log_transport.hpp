// CandumpLogTransport: a candump log replayed as a CanTransport.
//
// Every frame is delivered with its logged time as the arrival stamp, so that a replay decodes to
// the same stamped radar frames as the live drive did. Two paces:
//   - kAsFastAsPossible: each Receive returns the next record at once (offline decoding, tests);
//   - kRecorded: the first record is delivered at once and each later one when the clock has
//     advanced by its logged offset from the first, divided by `speed` (2.0 replays twice as
//     fast). Receive honours its timeout: if the next record is due later, it sleeps for the
//     timeout and reports kTimeout. A log whose stamps step backwards (several interfaces merged)
//     delivers the stepped-back records at once.
// The clock is a seam (clock.hpp): the default SteadyClock for real replay, a ManualClock in tests.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "radcal/can/can_transport.hpp"
#include "radcal/core/result.hpp"
#include "radcal/io/candump.hpp"
#include "radcal/platform/clock.hpp"

namespace radcal::can {

enum class ReplayPace { kAsFastAsPossible, kRecorded };

struct CandumpReplayOptions {
  ReplayPace pace = ReplayPace::kAsFastAsPossible;
  /// Speed factor of kRecorded (> 0, finite).
  double speed = 1.0;

  bool IsValid(std::string* why = nullptr) const;
};

class CandumpLogTransport final : public CanTransport {
 public:
  /// `options` must be valid (asserted). `clock` (if not null) must outlive the transport.
  CandumpLogTransport(std::vector<io::CandumpRecord> records, const CandumpReplayOptions& options,
                      platform::Clock* clock = nullptr);

  /// Reads a log with io::ReadCandumpLog (bad lines are collected, not fatal: see line_errors()).
  /// Errors: those of ReadCandumpLog (unreadable file), kInvalidArgument for invalid options.
  static Result<std::unique_ptr<CandumpLogTransport>> Open(const std::filesystem::path& path,
                                                           const CandumpReplayOptions& options,
                                                           platform::Clock* clock = nullptr);

  Result<CanReception> Receive(Duration timeout) override;

  /// The log's bad lines ("file:line: ..."), skipped by the replay.
  const std::vector<Error>& line_errors() const { return line_errors_; }
  std::size_t size() const { return records_.size(); }
  /// Records delivered so far.
  std::size_t delivered() const { return next_; }

 private:
  std::vector<io::CandumpRecord> records_;
  CandumpReplayOptions options_;
  platform::SteadyClock steady_clock_;
  platform::Clock* clock_;
  std::size_t next_ = 0;
  Timestamp replay_start_;  // clock time at which the first record was delivered
  std::vector<Error> line_errors_;
};

}  // namespace radcal::can
